% =====================================================================================
%  Query templates (SEMANTICS.md section 3): one program part per query type, grounded
%  with the query's arguments. Each adds its hard constraint while its external
%  query(...) atom is true, so a session switches it on and off without re-grounding.
%  a agent, x y vertices, s time, n steps, m count, l length.
%  Input: beyond/4 (mmapf.lp's header), #defined so that warnings stay on.
% =====================================================================================

#defined beyond/4.

% ---- QW1: a never waits at x -------------------------------------------------------
#program qw1(a,x).
#external query(qw1,a,x).
:- query(qw1,a,x), plan(a,T,x), plan(a,T+1,x), vertex(x).

% ---- QW2: a does not wait at x at s ------------------------------------------------
#program qw2(a,x,s).
#external query(qw2,a,x,s).
:- query(qw2,a,x,s), plan(a,s,x), plan(a,s+1,x).

% ---- QW3: a is not at x at all of s..s+n -------------------------------------------
#program qw3(a,x,s,n).
#external query(qw3,a,x,s,n).
:- query(qw3,a,x,s,n), plan(a,T,x) : time(T), s <= T, T <= s+n.

% ---- QW4: waiting n or more times at x within s..s+n-1 is rejected ------------------
#program qw4(a,x,s,n).
#external query(qw4,a,x,s,n).
:- query(qw4,a,x,s,n), #count { T : plan(a,T,x), plan(a,T+1,x), s <= T, T < s+n } >= n.

% ---- QC1: a never charges at x -----------------------------------------------------
#program qc1(a,x).
#external query(qc1,a,x).
:- query(qc1,a,x), charge(a,T), plan(a,T,x).
% so a cannot get beyond the stations left (redundant: otherwise its battery runs out first,
% or it crosses more than K obstacle cells)
:- query(qc1,a,x), plan(a,T,X), beyond(a,x,X,K), not ranOut(a), not crosses(a,K).

% ---- QC2: a does not charge at time s (at any station) ------------------------------
#program qc2(a,s).
#external query(qc2,a,s).
:- query(qc2,a,s), charge(a,s).

% ---- QC3: a does not charge at x at s ----------------------------------------------
#program qc3(a,x,s).
#external query(qc3,a,x,s).
:- query(qc3,a,x,s), charge(a,s), plan(a,s,x).

% ---- QC4: a charging m or more times is rejected -----------------------------------
#program qc4(a,m).
#external query(qc4,a,m).
:- query(qc4,a,m), #count { T : charge(a,T) } >= m.

% ---- QP1: a plan length of l or more is rejected -----------------------------------
#program qp1(a,l).
#external query(qp1,a,l).
:- query(qp1,a,l), planLength(a,L), L >= l.

% ---- QP2: a never occupies x -------------------------------------------------------
#program qp2(a,x).
#external query(qp2,a,x).
:- query(qp2,a,x), plan(a,T,x).
% so a does not charge at x either: as for QC1 (beyond/4 is only given for stations)
:- query(qp2,a,x), plan(a,T,X), beyond(a,x,X,K), not ranOut(a), not crosses(a,K).

% ---- QP3: a is not at x at s -------------------------------------------------------
#program qp3(a,x,s).
#external query(qp3,a,x,s).
:- query(qp3,a,x,s), plan(a,s,x).

% ---- QP4: a never traverses the edge (x,y), normal or slow ---------------------------
#program qp4(a,x,y).
#external query(qp4,a,x,y).
:- query(qp4,a,x,y), move(a,T,x,y).
:- query(qp4,a,x,y), slow(a,T,x,y).

% ---- QP5: a does not start traversing (x,y) at s -----------------------------------
#program qp5(a,x,y,s).
#external query(qp5,a,x,y,s).
:- query(qp5,a,x,y,s), move(a,s,x,y).
:- query(qp5,a,x,y,s), slow(a,s,x,y).

% =====================================================================================
%  Beyond the paper (SEMANTICS.md section 6): what an agent must do. The contrastive and
%  foil types are made of these and the paper's parts (mmapf_ql/query/types.py): "why does
%  a visit x rather than y" is qp2(a,x) and visit(a,y). visit, at, traverse and follow are
%  also the native core's names (mmapf_ql/cbs), which answers them on large floors.
% =====================================================================================

% ---- visit: a occupies x at some time (QN1) -----------------------------------------
#program visit(a,x).
#external query(visit,a,x).
:- query(visit,a,x), not visit(a,x).

% ---- at: a is at x at s (QN2) --------------------------------------------------------
#program at(a,x,s).
#external query(at,a,x,s).
:- query(at,a,x,s), not plan(a,s,x).

% ---- traverse: a traverses the edge (x,y) at some time, normal or slow (QN6) --------
#program traverse(a,x,y).
#external query(traverse,a,x,y).
traverses(a,x,y) :- move(a,T,x,y).
traverses(a,x,y) :- slow(a,T,x,y).
:- query(traverse,a,x,y), not traverses(a,x,y).

% ---- follow: a is at x_i at time i for i = 0..k (QF2). The path is packed as a nested
%      tuple p = (x0,(x1,(...,(xk,())))) by mmapf_ql/solver/codec.py: a part has a fixed
%      number of parameters, a path any length. rest(a,p,I,R): R is the path from x_I on.
#program follow(a,p).
#external query(follow,a,p).
rest(a,p,0,p).
rest(a,p,I+1,R) :- rest(a,p,I,(_,R)).
:- query(follow,a,p), rest(a,p,I,(X,_)), not plan(a,I,X).

% ---- wait: a waits at x at some time (QN3; QN4, "a waits at x at s", is at(a,x,s) and
%      at(a,x,s+1), which the native core takes) ------------------------------------------
#program wait(a,x).
#external query(wait,a,x).
waits(a,x) :- plan(a,T,x), plan(a,T+1,x), vertex(x).
:- query(wait,a,x), not waits(a,x).

% ---- charge_at: a charges at x at some time (QN5; QR4's foil) -------------------------
#program charge_at(a,x).
#external query(charge_at,a,x).
charges(a,x) :- charge(a,T), plan(a,T,x).
:- query(charge_at,a,x), not charges(a,x).

% ---- move_at: a starts traversing (x,y) at s (QR3 on a slow edge; on a normal edge it is
%      at(a,y,s+1), which the native core takes) ------------------------------------------
#program move_at(a,x,y,s).
#external query(move_at,a,x,y,s).
:- query(move_at,a,x,y,s), not move(a,s,x,y), not slow(a,s,x,y).
