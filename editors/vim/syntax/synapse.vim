" Vim syntax file
" Language:   synapse (.syn preference programs)
" Filenames:  *.syn
"
" Follows the lexer in src/syntax/lexer.rs: `//` comments with `///` doc comments and
" `//!` module docs (`////` is an ordinary comment), holes `?name` and `?`, numbers
" with an optional unit right after them (`2.5 m`, `10 deg`, `150cm`), single-line
" strings. Groups are named synapseXxx and linked to the standard groups at the end.
"
" Priorities (:help syn-priority): a keyword beats a match that starts at the same
" place, and among matches the one defined last wins. So operators come before
" numbers (`-0.3` is a number, `x - 1` a minus), and comments come last (`//` is not
" two divisions).

if exists('b:current_syntax')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

syn case match
syn iskeyword @,48-57,_,192-255

" Keywords.
syn keyword synapseConditional when otherwise if then else
syn keyword synapseLogical     and or not
syn keyword synapseOperatorWord in
syn keyword synapseLearned     learned from optimal within
syn keyword synapseBoolean     true false
syn keyword synapseStructure   domain
syn keyword synapseInclude     import nextgroup=synapseModule skipwhite
syn match   synapseModule      "\h\w*\%(/\h\w*\)*" contained
syn keyword synapseDefine      concept builtin preference nextgroup=synapseDefName skipwhite
syn match   synapseDefName     "\h\w*" contained

" `bool`, `num`, … are types anywhere; `terrain` is a type after `:`, `->` or `|`
" and the built-in feature elsewhere, so the type match comes after the feature.
syn keyword synapseType        bool num meters degrees object
syn match   synapseBuiltin     "\<\%(terrain\|distance_to\|frontal_distance\|in_the_way\|slope\|depth\)\>"
syn match   synapseType        "\%(\%(:\|->\||\)\s*\)\@<=\<terrain\>"

" Parameter names: `:` only ever follows one.
syn match   synapseParam       "\<\h\w*\ze\s*:"

" `objects a, b` / `terrains c, d` in a domain block declare classes. The list ends
" before the next list or top-level keyword or `}`, so a half-typed block does not
" run on into the definitions after it.
syn region  synapseClassList   matchgroup=synapseClassKeyword start="\<\%(objects\|terrains\)\>"
      \ end="\%(\<\%(objects\|terrains\|domain\|concept\|builtin\|preference\|learned\|import\)\>\|}\)\@="
      \ contains=synapseClassName,synapseComment,synapseDocComment,synapseModuleDoc
syn match   synapseClassName   "\<\h\w*\>" contained

" A preference's label set `-> {safe, unsafe}`, and the label each rule gives.
syn region  synapseLabelSet    matchgroup=synapseBrace start="\%(->\s*\)\@<={" end="}" oneline
      \ contains=synapseLabelName
syn match   synapseLabelName   "\<\h\w*\>" contained
syn match   synapseLabel       "\<\h\w*\ze\s\+\%(when\|otherwise\)\>"

" Operators: `==` and friends after `=`, so the longer operator wins.
syn match   synapseAssign      "="
syn match   synapseComparison  "==\|!=\|<=\|>=\|<\|>"
syn match   synapseArithmetic  "[-+*/]"
syn match   synapseArrow       "->"
syn match   synapseRange       "\.\."
syn match   synapseUnion       "|"
" Common slips from other languages, which the front end rejects.
syn match   synapseError       "&&\|||\|!=\@!\|;"

" Numbers, with a sign where no operand precedes the `-`, and a unit right after.
syn match   synapseNumber      "\%(\%(\w\|)\)\@1<!-\)\=\<\d\+\%(\.\d\+\)\=\%([eE][+-]\=\d\+\)\="
      \ nextgroup=synapseUnit skipwhite
syn match   synapseInfinity    "\%(\%(\w\|)\)\@1<!-\)\=\<inf\>" nextgroup=synapseUnit skipwhite
syn match   synapseUnit        "\%(m\|cm\|deg\)\>" contained

" Holes: named (`?d_person`, `?_1`) and anonymous (`?`).
syn match   synapseHole        "?\w\+"
syn match   synapseAnonHole    "?\w\@!"

" Strings are single-line, as in the lexer.
syn region  synapseString      start=+"+ skip=+\\.+ end=+"+ end=+$+ oneline contains=synapseEscape
syn match   synapseEscape      "\\." contained

" Comments last: they beat `/` and everything else that starts at `//`.
syn keyword synapseTodo        TODO FIXME XXX NOTE contained
syn match   synapseDocCode     "`[^`]*`" contained
syn match   synapseComment     "//.*$" contains=synapseTodo,@Spell
syn match   synapseDocComment  "///\%(/\)\@!.*$" contains=synapseDocCode,@Spell
syn match   synapseModuleDoc   "//!.*$" contains=synapseDocCode,@Spell

hi def link synapseConditional  Conditional
hi def link synapseLogical      Operator
hi def link synapseOperatorWord Operator
hi def link synapseLearned      Keyword
hi def link synapseBoolean      Boolean
hi def link synapseStructure    Structure
hi def link synapseInclude      Include
hi def link synapseModule       Identifier
hi def link synapseDefine       Keyword
hi def link synapseDefName      Function
hi def link synapseType         Type
hi def link synapseBuiltin      Function
hi def link synapseParam        Identifier
hi def link synapseClassKeyword Structure
hi def link synapseClassName    Constant
hi def link synapseBrace        Delimiter
hi def link synapseLabelName    Constant
hi def link synapseLabel        Constant
hi def link synapseAssign       Operator
hi def link synapseComparison   Operator
hi def link synapseArithmetic   Operator
hi def link synapseArrow        Operator
hi def link synapseRange        Operator
hi def link synapseUnion        Operator
hi def link synapseError        Error
hi def link synapseNumber       Number
hi def link synapseInfinity     Number
hi def link synapseUnit         Type
hi def link synapseHole         Special
hi def link synapseAnonHole     Special
hi def link synapseString       String
hi def link synapseEscape       SpecialChar
hi def link synapseTodo         Todo
hi def link synapseDocCode      Special
hi def link synapseComment      Comment
hi def link synapseDocComment   SpecialComment
hi def link synapseModuleDoc    SpecialComment

let b:current_syntax = 'synapse'

let &cpo = s:cpo_save
unlet s:cpo_save
