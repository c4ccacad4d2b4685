% =====================================================================================
%  Preference (priority 0, below every objective): among equally good plans, prefer the
%  one that sends each agent through the fewest cells its current plan does not use, so an
%  alternative changes as little as it can. near is on while looking for an alternative;
%  was(A,X) is set from the current plan.
% =====================================================================================
#external near.
#external was(A,X) : poss(A,_,X).
#minimize { 1@0,A,X : visit(A,X), not was(A,X), near }.

% =====================================================================================
%  Guide (no cost), only in a program of its own (ProgramKey.guide): while a search looks
%  for a plan at a cost proven to be the least there is (a floor), the solver tries the
%  current plan's steps first; follows(A,T,X) is set from the current plan.
% =====================================================================================
#program guide.
#external follows(A,T,X) : poss(A,T,X).
#heuristic plan(A,T,X) : follows(A,T,X). [1,true]
