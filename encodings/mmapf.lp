% =====================================================================================
%  mMAPF: multi-modal multi-agent path finding with batteries (SEMANTICS.md sections 1-2)
%
%  Input facts (from mmapf_ql.solver.facts, never from user text):
%    vertex/1 edge/2 mode/3 obstacle/1 charging/1 agent/1 init/2 goal/2 waypoint/2
%    init_battery/2, #const t (horizon), #const b (max battery), at_goal(stay) (the goal rule),
%    poss(A,T,X)   agent A may stand on vertex X at time T (its window; see mmapf_ql.geometry),
%    socBound(B)   only plans whose sum of plan lengths is at most B (cost-bounded programs),
%    window/3, goalDistance/3, tourLength/3, ahead/5, behind/4, beyond/4: bounds for the
%                  redundant constraints (below),
%    relax(G)      constraint group G is relaxed into violate_* atoms and weak constraints,
%    strict(A)     agent A keeps its own constraints even where they are relaxed (a bounded
%                  program proved that an optimal answer breaks none of them),
%    weight(C,W,P) weight W at priority P of the weak constraint for violate_C.
%  Every constraint group derives its violate_* atoms only where it is relaxed (they pay at
%  priority 7, above the objective); where it is hard, its constraint is stated directly, in
%  a form whose size grows with the windows, not with the pairs of agents.
%  Each input is #defined, so that clingo's warnings stay on: a misspelt predicate is reported
%  ("atom does not occur in any rule head"), an input that is simply absent is not.
% =====================================================================================

#defined vertex/1.  #defined edge/2.   #defined mode/3.     #defined obstacle/1.  #defined charging/1.
#defined agent/1.   #defined init/2.   #defined goal/2.     #defined waypoint/2.  #defined init_battery/2.
#defined at_goal/1. #defined poss/3.   #defined socBound/1. #defined relax/1.     #defined strict/1.
#defined weight/3.

time(0..t).

% The groups an agent keeps or breaks on its own; firm(A,G): A keeps G.
own(goal;waypoint;obstacle;battery).
firm(A,G) :- agent(A), own(G), not relax(G).
firm(A,G) :- strict(A), own(G).

% ----------------------------------------------------------------------------------
%  Plan length: agent A stands on its goal at planLength(A,L). After that it has left the
%  floor, or with at_goal(stay) it stands on its goal until the longest plan ends.
%  An agent that stops short of its goal (goal relaxed) stays parked where it stopped
%  until the horizon: it is still on the floor, in the other agents' way.
% ----------------------------------------------------------------------------------
{ planLength(A,L) : poss(A,L,G) } = 1 :- agent(A), goal(A,G), firm(A,goal).
{ planLength(A,L) : poss(A,L,_) } = 1 :- agent(A), not firm(A,goal).
active(A,L-1) :- planLength(A,L), L > 0.
active(A,T-1) :- active(A,T), T > 0.
busy(T+1) :- active(_,T).                          % some plan lasts until T+1 or longer
:- socBound(B), #sum { L,A : planLength(A,L) } > B.

% The same bounds, switched on per solve in a warm program (mmapf_ql.engine.bounded.programs.limits):
% no plan of agent a longer than l, no sum of plan lengths above s.
#program limit(a,l).
#external query(limit,a,l).
:- query(limit,a,l), planLength(a,L), L > l.
#program limit_soc(s).
#external query(limit_soc,s).
:- query(limit_soc,s), #sum { L,A : planLength(A,L) } > s.

% A relaxed own group held to its constraint per solve (mmapf_ql.engine.bounded.relaxed, ``_breakers``):
% one warm program that relaxes every own group serves each question whose fewest violations
% can break only some of them, as the program relaxing those alone would, without a new grounding.
#program hold(g).
#external query(hold,g).
:- query(hold,g), g = goal,     violate_goal(_,_).
:- query(hold,g), g = waypoint, violate_waypoint(_,_).
:- query(hold,g), g = obstacle, violate_obstacle(_,_,_).
:- query(hold,g), g = battery,  violate_min_battery(_,_,_).
#program base.

% ----------------------------------------------------------------------------------
%  Generation: at each active step an agent on a vertex waits, moves along a normal
%  edge, or starts a slow edge (intransit at T+1, at the far end at T+2).
% ----------------------------------------------------------------------------------
plan(A,0,X) :- init(A,X).
1 { wait(A,T,X)   : poss(A,T+1,X) ;
    move(A,T,X,Y) : edge(X,Y), mode(X,Y,n), poss(A,T+1,Y) ;
    slow(A,T,X,Y) : edge(X,Y), mode(X,Y,s), poss(A,T+2,Y) } 1 :- plan(A,T,X), vertex(X), active(A,T).
plan(A,T+1,X)         :- wait(A,T,X).
plan(A,T+1,Y)         :- move(A,T,X,Y).
plan(A,T+1,intransit) :- slow(A,T,X,Y).
plan(A,T+2,Y)         :- slow(A,T,X,Y).
:- slow(A,T,X,Y), not active(A,T+1).               % a slow traversal ends by the plan's end

visit(A,X) :- plan(A,T,X), vertex(X).

parked(A,L+1,X) :- violate_goal(A,_), planLength(A,L), plan(A,L,X), L < t.
parked(A,T+1,X) :- parked(A,T,X), T < t.
stays(A,L+1,G)  :- at_goal(stay), planLength(A,L), goal(A,G), plan(A,L,G), busy(L+1).
stays(A,T+1,G)  :- stays(A,T,G), busy(T+1).

% ----------------------------------------------------------------------------------
%  Battery: one unit per step off a charging station (intransit is off); on a station
%  the agent may charge to b. charged(A,T,K): at T the battery of A holds at least K, an
%  order encoding: "empty" (not charged(A,T,1)) and "at least M" (the need constraints
%  below) are one literal each, where levels as values need one per value (docs/decisions.md:
%  the solver proves hard floors faster). Levels above t-T+1 at T are all "enough for the
%  rest of the horizon", so K stops there (the need levels never exceed it: they are ways
%  still to go), and an agent whose battery outlasts the horizon (drains/1 false: real
%  floors' batteries) has no levels at all. With the battery group relaxed an empty battery
%  stays empty (SEMANTICS.md lets it go below 0; only the moment it reaches 0 counts).
% ----------------------------------------------------------------------------------
{ charge(A,T) } :- plan(A,T,X), charging(X), active(A,T).
drains(A) :- init_battery(A,B), B <= t.
charged(A,0,1..B)     :- init_battery(A,B), drains(A).
charged(A,T+1,K)      :- charge(A,T), drains(A), K = 1..b, K <= t-T.
charged(A,T+1,K-1)    :- charged(A,T,K), active(A,T), K > 1.

% ==================================================================================
%  Constraint group: collision (vertex collisions, swaps, slow-edge conflicts)
%  Hard: at most one agent on a cell at a time (one count per cell and time, not one
%  constraint per pair of agents), no edge used both ways at once.
% ==================================================================================
spot(T,X)        :- poss(_,T,X).                   % where an agent may be at T
spot(T,X)        :- parked(_,T,X).
spot(T,G)        :- at_goal(stay), goal(_,G), time(T).
:- spot(T,X), #count { A : plan(A,T,X) ; A : parked(A,T,X) ; A : stays(A,T,X) } > 1, not relax(collision).
:- move(A1,T,X,Y), move(A2,T,Y,X), A1 < A2, not relax(collision).
:- slow(A1,T,X,Y), slow(A2,T-1,Y,X), A1 != A2, not relax(collision).
:- slow(A1,T,X,Y), slow(A2,T,Y,X), A1 < A2, not relax(collision).

occupies(A,T,X) :- relax(collision), plan(A,T,X), vertex(X).
occupies(A,T,X) :- relax(collision), parked(A,T,X).
occupies(A,T,X) :- relax(collision), stays(A,T,X).
violate_collision(A1,A2,T,X)        :- occupies(A1,T,X), occupies(A2,T,X), A1 < A2.
violate_swap(A1,A2,T,X,Y)           :- relax(collision), move(A1,T,X,Y), move(A2,T,Y,X), A1 < A2.
violate_slow_collision1(A1,A2,T,X,Y) :- relax(collision), slow(A1,T,X,Y), slow(A2,T-1,Y,X), A1 != A2.
violate_slow_collision2(A1,A2,T,X,Y) :- relax(collision), slow(A1,T,X,Y), slow(A2,T,Y,X), A1 < A2.
:~ violate_collision(A1,A2,T,X),        weight(collision,W,P).        [W@P, vc,  A1,A2,T,X]
:~ violate_swap(A1,A2,T,X,Y),           weight(swap,W,P).             [W@P, vs,  A1,A2,T,X,Y]
:~ violate_slow_collision1(A1,A2,T,X,Y), weight(slow_collision1,W,P). [W@P, vsc1,A1,A2,T,X,Y]
:~ violate_slow_collision2(A1,A2,T,X,Y), weight(slow_collision2,W,P). [W@P, vsc2,A1,A2,T,X,Y]

% ==================================================================================
%  Constraint group: goal (the agent ends its plan on its goal)
% ==================================================================================
:- goal(A,X), planLength(A,L), not plan(A,L,X), firm(A,goal).
violate_goal(A,X) :- goal(A,X), planLength(A,L), not plan(A,L,X), not firm(A,goal).
:~ violate_goal(A,X), weight(goal,W,P). [W@P, vg, A,X]

% ==================================================================================
%  Constraint group: waypoint (every waypoint is visited by the end of the plan)
% ==================================================================================
:- waypoint(A,X), not visit(A,X), firm(A,waypoint).
violate_waypoint(A,X) :- waypoint(A,X), not visit(A,X), not firm(A,waypoint).
:~ violate_waypoint(A,X), weight(waypoint,W,P). [W@P, vw, A,X]

% ==================================================================================
%  Constraint group: obstacle (no agent stands on an obstacle)
% ==================================================================================
:- plan(A,T,X), obstacle(X), firm(A,obstacle).
violate_obstacle(A,T,X) :- plan(A,T,X), obstacle(X), not firm(A,obstacle).
:~ violate_obstacle(A,T,X), weight(obstacle,W,P). [W@P, vo, A,T,X]

% ==================================================================================
%  Constraint group: battery (the level stays above 0 before the end of the plan;
%  violate_min_battery marks the moment it runs out, not the steps it stays empty)
% ==================================================================================
:- active(A,T), drains(A), not charged(A,T,1), firm(A,battery).
% it ran out at T: empty now, not at T-1 (or empty from the start)
violate_min_battery(A,T,X) :- plan(A,T,X), active(A,T), not charged(A,T,1), not firm(A,battery),
                              charged(A,T-1,1).
violate_min_battery(A,0,X) :- plan(A,0,X), active(A,0), init_battery(A,0), not firm(A,battery).
:~ violate_min_battery(A,T,X), weight(min_battery,W,P). [W@P, vb, A,T]

#show plan/3.
#show planLength/2.
#show charge/2.
#show violate_collision/4.
#show violate_swap/5.
#show violate_slow_collision1/5.
#show violate_slow_collision2/5.
#show violate_goal/2.
#show violate_waypoint/2.
#show violate_obstacle/3.
#show violate_min_battery/3.

% Ties: equally good answer sets that differ in what they violate (projection on violate_*).
#project violate_collision/4.
#project violate_swap/5.
#project violate_slow_collision1/5.
#project violate_slow_collision2/5.
#project violate_goal/2.
#project violate_waypoint/2.
#project violate_obstacle/3.
#project violate_min_battery/3.
% ==================================================================================
%  Redundant constraints: consequences of the rules above, stated so the solver need not
%  rediscover them while it proves an optimum (facts from mmapf_ql.geometry):
%    window(A,T,X)          the window with every constraint hard (given when windowed),
%    goalDistance(A,G,K), tourLength(A,W,K): the shortest way to A's goal (through all its
%                           waypoints), with obstacles impassable (K=hard) or passable (K=soft),
%    ahead(A,X,W,D,K), behind(A,W,X,D): from X to waypoint W (K=waypoint) or through it to
%                           the goal (K=goal) takes D steps; from the start through W to X took
%                           D steps (obstacles impassable),
%    need(A,X,M), needVia(A,X,W,M): on X (with waypoint W still to visit) A's battery must be
%                           at least M, or it runs out before a station or the end of its tour,
%    beyond(A,S,X,K)        without charging at S, A's battery runs out before it gets to X,
%                           even standing on up to K obstacle cells (K=1 only if relaxed),
%    toGo(A,X,S,K,D,R), unvisited(A,S,W): on X, with no waypoint seen but those of the set S
%                           (W is not among them) and a charge of at most K (K=b: any), A
%                           needs at least D more steps to finish its tour, relying on what R
%                           says: its battery lasts and it stands on no obstacle (R=kept), only
%                           the latter (R=empty: its battery may run out), only the former
%                           (R=across: it may cross obstacles) or neither (R=both).
%  An agent that reaches its goal and stands on no obstacle stays inside its hard window and
%  is no shorter than its hard bounds; with obstacles relaxed the soft bounds hold for all.
% ==================================================================================
#defined windowed/0. #defined window/3. #defined goalDistance/3. #defined tourLength/3.
#defined ahead/5.    #defined behind/4.     #defined need/3.      #defined needVia/4.
#defined toGo/6.     #defined unvisited/3.

missesGoal(A)     :- violate_goal(A,_).
missesWaypoint(A) :- violate_waypoint(A,_).
hitsObstacle(A)   :- violate_obstacle(A,_,_).
ranOut(A)         :- violate_min_battery(A,_,_).
crosses(A,0)      :- hitsObstacle(A).  % stands on more than 0 (1) obstacle cells
crosses(A,1)      :- agent(A), #count { T : violate_obstacle(A,T,_) } > 1.
exempt(A,hard) :- hitsObstacle(A).
:- plan(A,T,X), vertex(X), windowed, not window(A,T,X), not missesGoal(A), not hitsObstacle(A).
:- planLength(A,L), goalDistance(A,G,K), L < G, not missesGoal(A), not exempt(A,K).
:- planLength(A,L), tourLength(A,W,K), L < W, not missesGoal(A), not missesWaypoint(A), not exempt(A,K).

% The waypoints still to visit bound the rest of the plan; those visited, the time taken so far
% (without these the solver searches the order of the visits blindly: 17 s -> 0.3 s on M2).
seen(A,W,T)   :- plan(A,T,W), waypoint(A,W).
seen(A,W,T+1) :- seen(A,W,T), time(T+1).
unless(A,goal) :- missesGoal(A).
:- plan(A,T,X), ahead(A,X,W,D,K), not seen(A,W,T), not active(A,T+D-1),
   not violate_waypoint(A,W), not unless(A,K), not hitsObstacle(A).
:- plan(A,T,X), behind(A,W,X,D), seen(A,W,T), T < D, not hitsObstacle(A).

% The charge left bounds where an agent can still be: a station must be near enough to reach
% before the battery is empty, or the goal (through the waypoints left) before it runs out
% (without these the solver finds out only when it gets there: Π's first plan 73 s -> 23 s on a
% generated M2-sized floor whose agents must charge on the way).
:- plan(A,T,X), need(A,X,M), drains(A), not charged(A,T,M),
   not ranOut(A), not missesGoal(A), not hitsObstacle(A).
:- plan(A,T,X), needVia(A,X,W,M), drains(A), not charged(A,T,M), not seen(A,W,T),
   not ranOut(A), not missesGoal(A), not violate_waypoint(A,W), not hitsObstacle(A).

% Where an agent stands, what it has seen and what it carries bound its plan length: its own
% shortest way from there (the waypoints left, the stations it must stop at, the slow edges)
% still lies ahead (without these the solver learns each dead end of the charging schedule one
% by one: Π on a generated M2-sized floor 30 s -> 0.9 s, any plan at all there 9 s -> 0.5 s).
% The bound holds for an agent that reaches its goal, visits the waypoints outside S and breaks
% none of what the bound relies on; one that skips a waypoint has the bound of a larger S, and a
% weaker bound (one that spares a group) is for an agent that does break that group.
relies(kept,battery). relies(kept,obstacle). relies(empty,obstacle). relies(across,battery).
spares(empty,battery). spares(across,obstacle). spares(both,battery). spares(both,obstacle).
breaks(A,battery)  :- ranOut(A).
breaks(A,obstacle) :- hitsObstacle(A).
:- toGo(A,X,S,K,D,R), K < b, plan(A,T,X), drains(A), T <= t-K, not charged(A,T,K+1), not active(A,T+D-1),
   not seen(A,W,T) : unvisited(A,S,W); not breaks(A,G) : relies(R,G); breaks(A,G) : spares(R,G);
   not violate_waypoint(A,W) : unvisited(A,S,W); not missesGoal(A).
:- toGo(A,X,S,b,D,R), plan(A,T,X), not active(A,T+D-1),
   not seen(A,W,T) : unvisited(A,S,W); not breaks(A,G) : relies(R,G); breaks(A,G) : spares(R,G);
   not violate_waypoint(A,W) : unvisited(A,S,W); not missesGoal(A).
