% EVOLT standard background knowledge (SPEC sections 3 and 9).
%
% The paper's "minimal common knowledge": the type table and atomic,
% domain-free relations.  A candidate relation has a typed argument in every
% head position: r(Before:s1, Param:s2, After:s3) explains a change of a
% feature by an action parameter, r(Before:s1, After:s3) a change without one.
% A variable that occurs only in the body of a candidate (C, CX, CY) is a
% theory constant: EVOLT solves it from the data (SPEC 5.3).
%
% This file is ordinary Prolog: SWI-Prolog can consult it too (there the
% constant-free relations behave the same; `=:=` is exact in SWI-Prolog and
% within tolerance in EVOLT).  It avoids `mod` on floats, which SWI-Prolog
% rejects, and normalises angles with floor/1 instead.

% ---------------------------------------------------------------------------
% Types (SPEC 3)

type(num).                  % a base type: any number
type(bool).                 % 0 or 1
type(obj).                  % an object identifier (an atom)
type(dist, num).            % a distance is a number
type(angle, num).           % degrees, 0 =< x < 360
type(pos, [num, num]).      % a position: a list of two numbers
alias(angl, angle).         % the paper spells angle both ways
alias(truthVal, bool).
class(arith, [num, pos, dist]).
class(comp, [num, obj]).
class(spatial, [pos, dist, angle, obj]).
class(logic, [bool, obj]).

% ---------------------------------------------------------------------------
% Arithmetic on numbers, with the action parameter

% add_to(X, Y, Z): Z = X + Y.
add_to(X:num, Y:num, Z:num) :- Z =:= X + Y.

% sub_from(X, Y, Z): Z = X - Y.
sub_from(X:num, Y:num, Z:num) :- Z =:= X - Y.

% mult_by(X, Y, Z): Z = X * Y.
mult_by(X:num, Y:num, Z:num) :- Z =:= X * Y.

% set_to(_, Y, Z): Z = Y, the parameter is the new value.
set_to(_:num, Y:num, Z:num) :- Z =:= Y.

% scaled_add(X, Y, Z): Z = X + C * Y, C a theory constant.
scaled_add(X:num, Y:num, Z:num) :- Z =:= X + C * Y.

% ---------------------------------------------------------------------------
% Angles, in degrees, compared modulo 360

% rotated_by(A, G, B): B = (A + G) mod 360.
rotated_by(A:angle, G:angle, B:angle) :- std_same_angle(B, A + G).

% rotated_by_neg(A, G, B): B = (A - G) mod 360.
rotated_by_neg(A:angle, G:angle, B:angle) :- std_same_angle(B, A - G).

% rotated(A, B): B = (A + C) mod 360, C a theory constant in [0, 360).
rotated(A:angle, B:angle) :- std_angle_norm(B - A, N), C =:= N.

% std_angle_norm(X, N): N is the angle X brought into [0, 360).
std_angle_norm(X, N) :- N is X - 360 * floor(X / 360).

% std_same_angle(A, B): A and B are the same direction.  Their difference,
% brought into [0, 360), is 0 or (for float noise just below a full turn) 360.
std_same_angle(A, B) :-
    std_angle_norm(A - B, D),
    ( D =:= 0 -> true ; D =:= 360 ).

% ---------------------------------------------------------------------------
% Positions [X, Y], with the action parameter

% travel_x([X1,Y], D, [X2,Y]): X2 = X1 + C * D, y unchanged.
travel_x([X1, Y]:pos, D:num, [X2, Y]:pos) :- X2 =:= X1 + C * D.

% travel_y([X,Y1], D, [X,Y2]): Y2 = Y1 + C * D, x unchanged.
travel_y([X, Y1]:pos, D:num, [X, Y2]:pos) :- Y2 =:= Y1 + C * D.

% ---------------------------------------------------------------------------
% Objects, with the action parameter

% obj_set_to(_, O, O): the new object is the parameter.
obj_set_to(_:obj, O:obj, O:obj).

% ---------------------------------------------------------------------------
% Changes without a parameter: numbers

% incremented(X, Y): Y = X + 1.
incremented(X:num, Y:num) :- Y =:= X + 1.

% decremented(X, Y): Y = X - 1.
decremented(X:num, Y:num) :- Y =:= X - 1.

% offset(X, Y): Y = X + C, C a theory constant.
offset(X:num, Y:num) :- Y =:= X + C.

% scaled(X, Y): Y = C * X, C a theory constant.
scaled(X:num, Y:num) :- Y =:= C * X.

% set_to_constant(_, Y): Y = C, C a theory constant: the feature is set to a
% fixed value, whatever it was (a robot's heading set to 270 by every move
% west; the same value again when it already faced west).
set_to_constant(_:num, Y:num) :- Y =:= C.

% increased(X, Y): Y > X (exact).
increased(X:num, Y:num) :- Y > X.

% decreased(X, Y): Y < X (exact).
decreased(X:num, Y:num) :- Y < X.

% ---------------------------------------------------------------------------
% Changes without a parameter: positions

% shifted([X1,Y1], [X2,Y2]): X2 = X1 + CX, Y2 = Y1 + CY, theory constants.
shifted([X1, Y1]:pos, [X2, Y2]:pos) :- X2 =:= X1 + CX, Y2 =:= Y1 + CY.

% moved_along_x([X1,Y], [X2,Y]): x changed, y kept.
moved_along_x([X1, Y]:pos, [X2, Y]:pos) :- X1 =\= X2.

% moved_along_y([X,Y1], [X,Y2]): y changed, x kept.
moved_along_y([X, Y1]:pos, [X, Y2]:pos) :- Y1 =\= Y2.

% left_of([X1,_], [X2,_]): X1 < X2 (the paper's example; exact).
left_of([X1, _]:pos, [X2, _]:pos) :- X1 < X2.

% ---------------------------------------------------------------------------
% Changes without a parameter: truth values and objects

% became_true(0, 1): a truth value switched on.
became_true(0:bool, 1:bool).

% became_false(1, 0): a truth value switched off.
became_false(1:bool, 0:bool).

% toggled(X, Y): Y = 1 - X, either way.
toggled(X:bool, Y:bool) :- Y =:= 1 - X.

% acquired(none, O): from no object to object O.
acquired(none:obj, O:obj) :- O \== none.

% released(O, none): from object O to no object.
released(O:obj, none:obj) :- O \== none.

% ---------------------------------------------------------------------------
% Changes explained by another feature (bindings)
%
% F, F1 and F2 are *bindings*: pre/2 is called with the feature unbound, so it
% tries every numeric feature of the pre-state, and each feature that fits is
% a candidate of its own.  The theory names it, through the action's
% parameters when it can: where(plus_feature(X:num, Y:num),
% ['F' = weight(param(2))]) reads "Y = X + the weight of parameter 2".  Later
% observations are proved with the feature bound.

% plus_feature(X, Y): Y = X + V, V the value of a numeric feature F.
plus_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + V.

% minus_feature(X, Y): Y = X - V, V the value of a numeric feature F.
minus_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X - V.

% set_to_feature(_, Y): Y = V, the value of a numeric feature F.
set_to_feature(_:num, Y:num) :- pre(F, V:num), Y =:= V.

% scaled_feature(X, Y): Y = X + C * V, V the value of a numeric feature F,
% C a theory constant other than 1 and -1 (those are plus_feature and
% minus_feature).
scaled_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + C * V, C =\= 1, C =\= -1.

% offset_feature(X, Y): Y = X + V + C, V the value of a numeric feature F of
% the action's own objects (every key component of F is a parameter's value),
% C a theory constant other than 0 (that is plus_feature): a truck's fuel
% rate grows by its load plus 1.  (Over any feature, a feature that happened
% to have one value would fit every constant change.)
offset_feature(X:num, Y:num) :- pre(F, V:num), std_own_feature(F), Y =:= X + V + C, C =\= 0.

% std_own_feature(F): F is keyed by values of the action's parameters only,
% no value twice (distance(c1, c1), a city to itself, is constant).
std_own_feature(F) :- F =.. [_, K | Ks], \+ (member(A, [K | Ks]), \+ std_parameter_value(A)), std_distinct([K | Ks]).

% std_parameter_value(A): A is the value of one of the action's parameters.
std_parameter_value(A) :- param(_, P), P == A.

% std_distinct(L): no value twice in the list L.
std_distinct([]).
std_distinct([K | Ks]) :- \+ member(K, Ks), std_distinct(Ks).

% plus_product(X, Y): Y = X + V1 * V2, the values of numeric features F1, F2.
plus_product(X:num, Y:num) :- pre(F1, V1:num), pre(F2, V2:num), Y =:= X + V1 * V2.

% minus_product(X, Y): Y = X - V1 * V2, the values of numeric features F1, F2.
minus_product(X:num, Y:num) :- pre(F1, V1:num), pre(F2, V2:num), Y =:= X - V1 * V2.
