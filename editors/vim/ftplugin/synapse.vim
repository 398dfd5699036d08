" Vim filetype plugin for synapse (.syn preference programs): comments, indentation
" basics, and `gf` on import paths.

if exists('b:did_ftplugin')
  finish
endif
let b:did_ftplugin = 1

" `gcc`-style commenters and `gq` both need to know the comment leaders; the doc
" leaders come first so that `///` is not taken for `//` followed by `/`.
setlocal commentstring=//\ %s
setlocal comments=:///,://!,://
setlocal formatoptions-=t formatoptions+=croqlj

" Four spaces, as `synapse fmt` writes.
setlocal expandtab shiftwidth=4 softtabstop=4 autoindent

" A hole `?d_person` is one word for `*` and `w`; `?` itself is not a keyword
" character, so `*` on `d_person` finds every use of the hole.
setlocal iskeyword=@,48-57,_,192-255

" `import lib/extra` and `learned from "demos.toml"` name files: `gf` finds them.
setlocal suffixesadd=.syn
setlocal include=^\\s*import\\s\\+\"\\=
setlocal includeexpr=substitute(v:fname,'\"','','g')

let b:undo_ftplugin = 'setlocal commentstring< comments< formatoptions< expandtab<'
      \ . ' shiftwidth< softtabstop< autoindent< iskeyword< suffixesadd< include< includeexpr<'
