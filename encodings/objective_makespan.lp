% =====================================================================================
%  Objective "makespan": first the longest plan, then the number of charges.
%  Time step T costs 1 when some agent is still under way up to it (busy/1, mmapf.lp).
% =====================================================================================
#minimize { 1@2,T : busy(T) }.
#minimize { 1@1,A,T : charge(A,T) }.
