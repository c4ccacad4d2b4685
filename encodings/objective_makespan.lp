% =====================================================================================
%  Objective "makespan": first the longest plan, then the number of charges.
%  Time step T costs 1 when some agent is still on the floor after it.
% =====================================================================================
#minimize { 1@2,T : planLength(A,L), time(T), 1 <= T, T <= L }.
#minimize { 1@1,A,T : charge(A,T) }.
