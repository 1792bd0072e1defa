% Background knowledge for MiniGrid logs (data/minigrid).
%
% The agent steps one cell along its heading: east (0 degrees) is x + 1,
% south (90) y + 1, west (180) x - 1, north (270) y - 1.  ahead/2 reads the
% heading from the pre-state.  pickable/1 is a condition relation: a typed
% predicate of arity 1, tried by `evolt learn --conditions` on every
% feature and parameter whose value is an object.

ahead([X1, Y1]:pos, [X2, Y2]:pos) :-
    pre(agent_dir, D),
    heading(D, DX, DY),
    X2 =:= X1 + DX,
    Y2 =:= Y1 + DY.

heading(0, 1, 0).
heading(90, 0, 1).
heading(180, -1, 0).
heading(270, 0, -1).

pickable(O:obj) :- member(O, [key, ball, box]).
