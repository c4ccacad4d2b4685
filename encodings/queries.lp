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
