% An asprilo domain Md instance written for mmapf-ql's tests: a partial 7 x 5 grid (no nodes at
% (4,2), (4,3) and (4,4): a wall with a gap at the top and at the bottom), 3 robots and 3
% destination objects (docs/specification.md, "Domain Md").

#program base.

init(object(node,1),value(at,(1,1))).
init(object(node,2),value(at,(2,1))).
init(object(node,3),value(at,(3,1))).
init(object(node,4),value(at,(4,1))).
init(object(node,5),value(at,(5,1))).
init(object(node,6),value(at,(6,1))).
init(object(node,7),value(at,(7,1))).
init(object(node,8),value(at,(1,2))).
init(object(node,9),value(at,(2,2))).
init(object(node,10),value(at,(3,2))).
init(object(node,11),value(at,(5,2))).
init(object(node,12),value(at,(6,2))).
init(object(node,13),value(at,(7,2))).
init(object(node,14),value(at,(1,3))).
init(object(node,15),value(at,(2,3))).
init(object(node,16),value(at,(3,3))).
init(object(node,17),value(at,(5,3))).
init(object(node,18),value(at,(6,3))).
init(object(node,19),value(at,(7,3))).
init(object(node,20),value(at,(1,4))).
init(object(node,21),value(at,(2,4))).
init(object(node,22),value(at,(3,4))).
init(object(node,23),value(at,(5,4))).
init(object(node,24),value(at,(6,4))).
init(object(node,25),value(at,(7,4))).
init(object(node,26),value(at,(1,5))).
init(object(node,27),value(at,(2,5))).
init(object(node,28),value(at,(3,5))).
init(object(node,29),value(at,(4,5))).
init(object(node,30),value(at,(5,5))).
init(object(node,31),value(at,(6,5))).
init(object(node,32),value(at,(7,5))).

init(object(robot,1),value(at,(1,3))).
init(object(robot,2),value(at,(2,5))).
init(object(robot,3),value(at,(7,3))).

init(object(destination,1),value(at,(6,1))).
init(object(destination,2),value(at,(6,5))).
init(object(destination,3),value(at,(2,1))).
