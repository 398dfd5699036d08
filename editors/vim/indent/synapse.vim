" Vim indent file for synapse (.syn preference programs).
"
" One level inside each unclosed `{` or `(`, back out at the line that closes it.
" A rule's continuation lines (`and ...`, `or ...`) line up with its condition, as
" `synapse fmt` writes them:
"     safe   when is_on(sidewalk)
"                and not is_in_the_way()

if exists('b:did_indent')
  finish
endif
let b:did_indent = 1

setlocal indentexpr=GetSynapseIndent(v:lnum)
setlocal indentkeys=0{,0},0),!^F,o,O,=and\ ,=or\ 
setlocal nosmartindent nocindent

let b:undo_indent = 'setlocal indentexpr< indentkeys< smartindent< cindent<'

if exists('*GetSynapseIndent')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

" The line without its strings and trailing comment, so brackets and `//` inside
" `"..."` do not count.
function! s:Code(lnum) abort
  let line = substitute(getline(a:lnum), '"\%([^"\\]\|\\.\)*"\=', '""', 'g')
  return substitute(line, '//.*$', '', '')
endfunction

" Unclosed openers minus closers on a line.
function! s:NetBrackets(code) abort
  let opens = len(substitute(a:code, '[^{(]', '', 'g'))
  let closes = len(substitute(a:code, '[^})]', '', 'g'))
  return opens - closes
endfunction

function! s:IsContinuation(code) abort
  return a:code =~# '^\s*\%(and\|or\)\>'
endfunction

" The nearest line above `lnum` that is not a continuation: the rule line that a
" run of `and`/`or` lines belongs to.
function! s:RuleStart(lnum) abort
  let lnum = a:lnum
  while lnum > 1 && s:IsContinuation(s:Code(lnum))
    let lnum = prevnonblank(lnum - 1)
  endwhile
  return lnum
endfunction

function! GetSynapseIndent(lnum) abort
  let prev = prevnonblank(a:lnum - 1)
  if prev == 0
    return 0
  endif
  let code = s:Code(a:lnum)
  let prevcode = s:Code(prev)

  if s:IsContinuation(code)
    if s:IsContinuation(prevcode)
      return indent(prev)
    endif
    " Line up with the condition after `when`, else one level in.
    let column = matchend(prevcode, '^.\{-}\<when\s\+')
    return column >= 0 ? column : indent(prev) + shiftwidth()
  endif

  " After a run of continuation lines the next rule starts where the rule did.
  let base = prev
  if s:IsContinuation(prevcode)
    let base = s:RuleStart(prev)
  endif
  let ind = indent(base)

  let net = s:NetBrackets(prevcode)
  if net > 0
    let ind += shiftwidth()
  elseif net < 0 && prevcode !~# '^\s*[})]'
    " The previous line closed something it did not open, e.g. the `)` ending a
    " parameter list that spans lines: back to the level of what it opened.
    let ind -= shiftwidth()
  endif
  if code =~# '^\s*[})]'
    let ind -= shiftwidth()
  endif
  return ind < 0 ? 0 : ind
endfunction

let &cpo = s:cpo_save
unlet s:cpo_save
