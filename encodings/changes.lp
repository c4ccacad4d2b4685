% =====================================================================================
%  Minimal changes (SEMANTICS.md section 6, "what would let a ..."): the fewest changes of the
%  floor among removing an obstacle, making a slow edge normal and adding a station on a free
%  cell, such that the question's hard constraint has a plan no costlier than the current one.
%  Loaded only for such programs (mmapf_ql/engine/minimal.py). The program is grounded on the
%  floor with every change made (no obstacles, every slow edge normal, a station on every
%  free cell where a battery can run out: its geometry bounds every changed floor's plans);
%  the facts say what the floor was:
%    removable(X)    X is an obstacle: a plan that stands on it removes it,
%    slowEdge(X,Y)   (X,Y) is slow: it keeps mode(X,Y,s) besides n, and a plan that moves
%                    along it in one step makes it normal (both ways, one change),
%    built(X)        X is a station: charging anywhere else adds one there.
%  Each change costs 1 at priority 20, above the objective: the fewest changes first, then the
%  best plan with them, then the one closest to the current plan.
% =====================================================================================
#defined removable/1. #defined slowEdge/2. #defined built/1.

removed(X)      :- plan(_,_,X), removable(X).
normalized(X,Y) :- move(_,_,X,Y), slowEdge(X,Y).
normalized(Y,X) :- normalized(X,Y).
:- normalized(X,Y), slow(_,_,X,Y).                  % a normal edge has no slow traversals
added(X)        :- charge(A,T), plan(A,T,X), not built(X).

changed(remove,X,X) :- removed(X).
changed(normal,X,Y) :- normalized(X,Y), X < Y.
changed(station,X,X) :- added(X).
:~ changed(K,X,Y). [1@20, K,X,Y]

% No more than n changes (``set change-budget``).
#program change_budget(n).
#external query(change_budget,n).
:- query(change_budget,n), #count { K,X,Y : changed(K,X,Y) } > n.

% No costlier than the current plan under the objective, lexicographically: a sum of plan
% lengths (or a makespan) of at most s, and at most c charges where it is exactly s.
#program no_costlier(s,c).
#external query(no_costlier,s,c).
:- query(no_costlier,s,c), #sum { L,A : planLength(A,L) } > s.
:- query(no_costlier,s,c), #sum { L,A : planLength(A,L) } = s, #count { A,T : charge(A,T) } > c.
#program no_costlier_makespan(s,c).
#external query(no_costlier_makespan,s,c).
:- query(no_costlier_makespan,s,c), planLength(_,L), L > s.
:- query(no_costlier_makespan,s,c), #max { L : planLength(_,L) } = s, #count { A,T : charge(A,T) } > c.
