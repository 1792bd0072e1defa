% Background knowledge for the grid robot with a wall (data/gridworld).
%
% The robot's own physics comes from bk/robot.pl (give both files).  This
% file adds one condition relation: clear_ahead/1 has a single typed head
% argument, so `evolt learn --conditions` tries it on every position of a
% pre-state.  It reads the heading, the wall and the distance commanded from
% the occurrence: a move of D units covers 2 * D cells, and the wall at
% wall_x stops any move that would cross it.

clear_ahead([X, _]:pos) :-
    pre(r_orient, 0),
    pre(wall_x, W),
    param(1, D),
    X + 2 * D < W.
clear_ahead([X, _]:pos) :-
    pre(r_orient, 180),
    pre(wall_x, W),
    param(1, D),
    ( W > X ; W < X - 2 * D ).
