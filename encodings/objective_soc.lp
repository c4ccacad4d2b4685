% =====================================================================================
%  Objective "soc": first the sum of plan lengths, then the number of charges.
% =====================================================================================
#minimize { L@2,A : planLength(A,L) }.
#minimize { 1@1,A,T : charge(A,T) }.
