% Background knowledge for the paper's grid robot (data/robot, data/blocked).
%
% The robot drives along its heading: east (0 degrees) or west (180).  The
% standard travel_x/3 cannot say which way it went, so this file replaces it
% with the paper's version, which reads the orientation from the pre-state:
% x grows by Z * C * D, Z = 1 heading east and -1 heading west, and the
% theory constant C (cells per unit of distance) is solved from the data.

key(obj_pos, 1).

travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :-
    orientation_we(Z),
    X2 =:= X1 + Z * C * D.

orientation_we(1) :- pre(r_orient, 0).
orientation_we(-1) :- pre(r_orient, 180).
