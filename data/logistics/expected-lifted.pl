% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/logistics/actions.pl data/logistics/states.pl; bk: bk/std.pl data/logistics/domain.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; conditions: max-tests 2
% Written by hand from domain.pddl's true effects: the theory that lifting
% (object parameters naming features) with --conditions should learn here.
% Preserves are abbreviated to the lifted features.
action_theory(drive, [P1:obj, P2:obj, P3:obj], relation_is([
    ['fuel-used', [increased(X:num, Y:num), where(plus_feature(X:num, Y:num), ['F' = distance(param(2), param(3))]), where(plus_feature(X:num, Y:num), ['F' = distance(param(3), param(2))])]],
    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [fuel(param(1)), [decreased(X:num, Y:num), where(minus_feature(X:num, Y:num), ['F' = distance(param(2), param(3))]), where(minus_feature(X:num, Y:num), ['F' = distance(param(3), param(2))])]]
])).
action_observed(drive, 7, 7).
action_preserves(drive, [current_load(param(1)), distance(param(2), param(3)), distance(param(3), param(2)), road(param(2), param(3)), road(param(3), param(2))]).
action_changes(drive, ['fuel-used', at(param(1), param(2)), at(param(1), param(3)), fuel(param(1))]).
action_requires(drive, [at(param(1), param(2)) = 1, at(param(1), param(3)) = 0, road(param(2), param(3)) = 1]).

action_theory(load, [P1:obj, P2:obj, P3:obj], relation_is([
    ['pkg-at'(param(1), param(3)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [current_load(param(2)), [increased(X:num, Y:num), where(plus_feature(X:num, Y:num), ['F' = weight(param(1))])]],
    [in(param(1), param(2)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(load, 3, 3).
action_preserves(load, [at(param(2), param(3)), fuel(param(2)), weight(param(1))]).
action_changes(load, ['pkg-at'(param(1), param(3)), current_load(param(2)), in(param(1), param(2))]).
action_requires(load, ['pkg-at'(param(1), param(3)) = 1, at(param(2), param(3)) = 1, in(param(1), param(2)) = 0]).

action_theory(refuel, [P1:obj, P2:obj], relation_is([
    [fuel(param(1)), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 10])]]
])).
action_observed(refuel, 3, 3).
action_preserves(refuel, [at(param(1), param(2)), current_load(param(1))]).
action_changes(refuel, [fuel(param(1))]).
action_requires(refuel, [at(param(1), param(2)) = 1]).

action_theory(unload, [P1:obj, P2:obj, P3:obj], relation_is([
    ['pkg-at'(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [current_load(param(2)), [decreased(X:num, Y:num), where(minus_feature(X:num, Y:num), ['F' = weight(param(1))])]],
    [in(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(unload, 4, 4).
action_preserves(unload, [at(param(2), param(3)), fuel(param(2)), weight(param(1))]).
action_changes(unload, ['pkg-at'(param(1), param(3)), current_load(param(2)), in(param(1), param(2))]).
action_requires(unload, ['pkg-at'(param(1), param(3)) = 0, at(param(2), param(3)) = 1, in(param(1), param(2)) = 1]).
