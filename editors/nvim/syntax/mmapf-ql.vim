" Highlighting for mmapf-ql query scripts (*.mmq); the VS Code grammar uses the same groups.
if exists('b:current_syntax')
  finish
endif
syntax case ignore
syntax keyword mmqQuestion why does doesnt did didnt must not is was there what if would happen let
syntax match mmqQuestion "\<\(does\|did\)n['’]t\>"
syntax keyword mmqAction wait stay charge visit pass through move go travel have need follow
syntax keyword mmqAction waiting staying charging visiting passing moving going travelling traveling
syntax keyword mmqAction arrive arriving started had blocked free
syntax keyword mmqWord the instance a no solution from to at for less fewer smaller shorter than whose length time times step steps timestep any
syntax keyword mmqWord rather instead of were an obstacle charger edge slow normal its goal battery waypoint horizon
syntax keyword mmqName agent robot cell location vertex station nextgroup=mmqId skipwhite
syntax match mmqId "\<[A-Za-z0-9_]\+\>" contained
syntax match mmqCommand "^\s*\<\(load\|plan\|assume\|accept\|undo\|reset\|show\|set\)\>"
syntax match mmqNumber "\<\d\+\(\.\d\+\)\=\>"
syntax region mmqString start=+"+ skip=+\\.+ end=+"\|$+
syntax match mmqComment "#.*$"
highlight default link mmqQuestion Keyword
highlight default link mmqAction Statement
highlight default link mmqWord Keyword
highlight default link mmqName Type
highlight default link mmqId Identifier
highlight default link mmqCommand PreProc
highlight default link mmqNumber Number
highlight default link mmqString String
highlight default link mmqComment Comment
let b:current_syntax = 'mmapf-ql'
