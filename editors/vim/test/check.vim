" Run by run.sh inside `nvim --headless` with editors/vim first on 'runtimepath'.
" Checks filetype detection, the ftplugin's options, the syntax group at chosen
" places in sample.syn, and that the indent file re-indents indent.syn unchanged.
" Writes one line per failure and a closing count to $SYNAPSE_VIM_TEST_LOG, then
" exits non-zero if anything failed.

let s:here = expand('<sfile>:p:h')
let s:failures = []
let s:passed = 0

function! s:Check(ok, what) abort
  if a:ok
    let s:passed += 1
  else
    call add(s:failures, 'FAIL ' . a:what)
  endif
endfunction

" The syntax group at the `nth` (0-based) occurrence of `needle` on line `lnum`.
function! s:GroupAt(lnum, needle, nth) abort
  let line = getline(a:lnum)
  let col = -1
  for i in range(a:nth + 1)
    let col = stridx(line, a:needle, col + 1)
    if col < 0
      return '<' . string(a:needle) . ' #' . a:nth . ' not on line ' . a:lnum . '>'
    endif
  endfor
  return synIDattr(synID(a:lnum, col + 1, 1), 'name')
endfunction

" --- detection and ftplugin ---------------------------------------------------
execute 'edit' fnameescape(s:here . '/sample.syn')
call s:Check(&filetype ==# 'synapse', 'filetype is synapse, got ' . string(&filetype))
call s:Check(get(b:, 'current_syntax', '') ==# 'synapse', 'syntax/synapse.vim loaded')
call s:Check(&l:commentstring ==# '// %s', 'commentstring is "// %s", got ' . string(&l:commentstring))
call s:Check(&l:comments =~# '^:///,://!,://', 'comments put doc leaders first, got ' . string(&l:comments))
call s:Check(&l:expandtab && &l:shiftwidth == 4, 'expandtab with shiftwidth 4')
call s:Check(&l:include ==# '^\s*import\s\+"\=', 'include finds imports, got ' . string(&l:include))
call s:Check(&l:indentexpr =~# 'GetSynapseIndent', 'indent/synapse.vim sets indentexpr, got ' . string(&l:indentexpr))

" Enter in a doc comment continues it with the same leader, not with `//`.
new
set filetype=synapse
call setline(1, '/// documents the next concept')
execute "normal! A\<CR>more"
call s:Check(getline(2) ==# '/// more', 'Enter continues a doc comment, got ' . string(getline(2)))
call setline(3, '//! the module')
execute "normal! 3GA\<CR>more"
call s:Check(getline(4) ==# '//! more', 'Enter continues a module doc, got ' . string(getline(4)))
bwipeout!

" --- syntax groups in sample.syn: [line, needle, nth, group] -------------------
let s:expected = [
      \ [1, '//!', 0, 'synapseModuleDoc'],
      \ [1, 'emergency', 0, 'synapseModuleDoc'],
      \ [2, 'import', 0, 'synapseInclude'],
      \ [2, 'prelude', 0, 'synapseModule'],
      \ [2, 'implied', 0, 'synapseComment'],
      \ [3, 'lib/extra', 0, 'synapseString'],
      \ [5, 'domain', 0, 'synapseStructure'],
      \ [6, 'objects', 0, 'synapseClassKeyword'],
      \ [6, 'barricade', 0, 'synapseClassName'],
      \ [7, 'terrains', 0, 'synapseClassKeyword'],
      \ [7, 'road', 0, 'synapseClassName'],
      \ [10, '///', 0, 'synapseDocComment'],
      \ [10, '`o`', 0, 'synapseDocCode'],
      \ [11, 'concept', 0, 'synapseDefine'],
      \ [11, 'is_far_away_from', 0, 'synapseDefName'],
      \ [11, 'o:', 0, 'synapseParam'],
      \ [11, 'object', 0, 'synapseType'],
      \ [11, 'meters', 0, 'synapseType'],
      \ [11, '->', 0, 'synapseArrow'],
      \ [11, 'bool', 0, 'synapseType'],
      \ [11, '= ', 0, 'synapseAssign'],
      \ [11, 'distance_to', 0, 'synapseBuiltin'],
      \ [11, '> alpha', 0, 'synapseComparison'],
      \ [12, 'banner', 0, 'synapseComment'],
      \ [13, 'builtin', 0, 'synapseDefine'],
      \ [13, 'distance_to', 0, 'synapseDefName'],
      \ [13, '|', 0, 'synapseUnion'],
      \ [13, 'terrain', 0, 'synapseType'],
      \ [14, 'terrain', 0, 'synapseType'],
      \ [14, 'terrain', 1, 'synapseBuiltin'],
      \ [14, '==', 0, 'synapseComparison'],
      \ [15, 'if', 0, 'synapseConditional'],
      \ [15, '>=', 0, 'synapseComparison'],
      \ [15, '10', 0, 'synapseNumber'],
      \ [15, 'm then', 0, 'synapseUnit'],
      \ [15, '-1.5', 0, 'synapseNumber'],
      \ [15, 'm else', 0, 'synapseUnit'],
      \ [15, 'm -', 0, ''],
      \ [15, '- 2', 0, 'synapseArithmetic'],
      \ [17, 'preference', 0, 'synapseDefine'],
      \ [17, 'is_safe', 0, 'synapseDefName'],
      \ [17, 'safe', 1, 'synapseLabelName'],
      \ [17, 'unsafe', 0, 'synapseLabelName'],
      \ [18, 'safe', 0, 'synapseLabel'],
      \ [18, 'when', 0, 'synapseConditional'],
      \ [18, 'and', 0, 'synapseLogical'],
      \ [18, '?d_person', 0, 'synapseHole'],
      \ [18, 'd_person', 0, 'synapseHole'],
      \ [18, 'in 0', 0, 'synapseOperatorWord'],
      \ [18, '0..', 0, 'synapseNumber'],
      \ [18, '..', 0, 'synapseRange'],
      \ [18, '30', 0, 'synapseNumber'],
      \ [19, 'not', 0, 'synapseLogical'],
      \ [19, '?max_slope', 0, 'synapseHole'],
      \ [20, '?)', 0, 'synapseAnonHole'],
      \ [21, 'unsafe', 0, 'synapseLabel'],
      \ [21, 'otherwise', 0, 'synapseConditional'],
      \ [24, 'learned', 0, 'synapseLearned'],
      \ [24, 'from', 0, 'synapseLearned'],
      \ [24, 'contingency', 0, 'synapseString'],
      \ [25, '= ', 0, 'synapseAssign'],
      \ [25, '2.152957', 0, 'synapseNumber'],
      \ [25, 'm ', 0, 'synapseUnit'],
      \ [25, 'optimal', 0, 'synapseLearned'],
      \ [26, 'deg', 0, 'synapseUnit'],
      \ [26, 'inf', 0, 'synapseInfinity'],
      \ [27, '?_1', 0, 'synapseHole'],
      \ [27, 'cm', 0, 'synapseUnit'],
      \ [27, 'true', 0, 'synapseBoolean'],
      \ [29, '&&', 0, 'synapseError'],
      \ [29, '||', 0, 'synapseError'],
      \ [29, '!c', 0, 'synapseError'],
      \ [29, ';', 0, 'synapseError'],
      \ [29, '->', 0, 'synapseArrow'],
      \ ]

for [s:lnum, s:needle, s:nth, s:group] in s:expected
  let s:actual = s:GroupAt(s:lnum, s:needle, s:nth)
  call s:Check(s:actual ==# s:group, printf('line %d %s #%d: expected %s, got %s',
        \ s:lnum, string(s:needle), s:nth, string(s:group), string(s:actual)))
endfor

" --- indentation: flatten indent.syn, re-indent it, compare ---------------------
execute 'edit' fnameescape(s:here . '/indent.syn')
let s:want = getline(1, '$')
silent %s/^\s\+//e
silent normal! gg=G
let s:got = getline(1, '$')
for s:i in range(len(s:want))
  call s:Check(get(s:got, s:i, '<missing>') ==# s:want[s:i], printf('indent line %d: expected %s, got %s',
        \ s:i + 1, string(s:want[s:i]), string(get(s:got, s:i, '<missing>'))))
endfor
set nomodified

let s:failed = len(s:failures)
call add(s:failures, printf('counts %d %d', s:passed, s:failed))
call writefile(s:failures, $SYNAPSE_VIM_TEST_LOG)
execute s:failed > 0 ? 'cquit 1' : 'qall!'
