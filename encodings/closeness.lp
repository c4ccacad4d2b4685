% =====================================================================================
%  Preference (priority 0, below every objective): among equally good plans, prefer the
%  one that sends each agent through the fewest cells its current plan does not use, so an
%  alternative changes as little as it can. near is on while looking for an alternative;
%  was(A,X) is set from the current plan.
% =====================================================================================
#external near.
#external was(A,X) : poss(A,_,X).
#minimize { 1@0,A,X : visit(A,X), not was(A,X), near }.
