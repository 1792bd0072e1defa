% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/logistics/actions.pl data/logistics/states.pl; bk: bk/std.pl data/logistics/domain.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
action_theory(drive, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['fuel-used', [increased(X:num, Y:num), where(plus_feature(X:num, Y:num), ['F' = distance(param(2), param(3))]), where(plus_feature(X:num, Y:num), ['F' = distance(param(3), param(2))])]],
    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [fuel(param(1)), [decreased(X:num, Y:num), where(minus_feature(X:num, Y:num), ['F' = distance(param(2), param(3))]), where(minus_feature(X:num, Y:num), ['F' = distance(param(3), param(2))])]]
])).
action_observed(drive, 7, 7).
action_preserves(drive, [current_load(param(1)), distance(param(2), param(3)), distance(param(3), param(2)), road(param(2), param(3)), road(param(3), param(2)), weight(p1), weight(p2), weight(p3)]).
action_changes(drive, ['fuel-used', at(param(1), param(2)), at(param(1), param(3)), fuel(param(1))]).

action_theory(load, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['pkg-at'(param(1), param(3)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [current_load(param(2)), [increased(X:num, Y:num), where(plus_feature(X:num, Y:num), ['F' = weight(param(1))]), where(set_to_feature(_:num, Y:num), ['F' = weight(param(1))])]],
    [in(param(1), param(2)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(load, 3, 3).
action_preserves(load, ['fuel-used', at(param(2), param(3)), at(t2, l4), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(param(2)), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(param(1))]).
action_changes(load, ['pkg-at'(param(1), param(3)), current_load(param(2)), in(param(1), param(2))]).

action_theory(refuel, [_P1:obj, _P2:obj], relation_is([
    [fuel(param(1)), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 10]), where(plus_product(X:num, Y:num), ['F1' = distance(l3, l4), 'F2' = weight(p2)]), where(plus_product(X:num, Y:num), ['F1' = distance(l4, l3), 'F2' = weight(p2)]), where(plus_product(X:num, Y:num), ['F1' = weight(p1), 'F2' = weight(p2)]), where(plus_product(X:num, Y:num), ['F1' = weight(p2), 'F2' = distance(l3, l4)]), where(plus_product(X:num, Y:num), ['F1' = weight(p2), 'F2' = distance(l4, l3)]), where(plus_product(X:num, Y:num), ['F1' = weight(p2), 'F2' = weight(p1)]), where(scaled_feature(X:num, Y:num), ['C' = 1.666666667, 'F' = distance(l1, l3)]), where(scaled_feature(X:num, Y:num), ['C' = 1.666666667, 'F' = distance(l3, l1)]), where(scaled_feature(X:num, Y:num), ['C' = 2, 'F' = weight(p2)]), where(scaled_feature(X:num, Y:num), ['C' = 2.5, 'F' = distance(l2, l3)]), where(scaled_feature(X:num, Y:num), ['C' = 2.5, 'F' = distance(l3, l2)]), where(scaled_feature(X:num, Y:num), ['C' = 3.33333333, 'F' = distance(l1, l2)]), where(scaled_feature(X:num, Y:num), ['C' = 3.33333333, 'F' = distance(l2, l1)]), where(scaled_feature(X:num, Y:num), ['C' = 3.33333333, 'F' = weight(p3)]), where(scaled_feature(X:num, Y:num), ['C' = 5, 'F' = distance(l3, l4)]), where(scaled_feature(X:num, Y:num), ['C' = 5, 'F' = distance(l4, l3)]), where(scaled_feature(X:num, Y:num), ['C' = 5, 'F' = weight(p1)])]]
])).
action_observed(refuel, 3, 3).
action_preserves(refuel, ['fuel-used', at(param(1), param(2)), at(t1, l1), current_load(param(1)), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(refuel, [fuel(param(1))]).

action_theory(unload, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['pkg-at'(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [current_load(param(2)), [decreased(X:num, Y:num), where(minus_feature(X:num, Y:num), ['F' = weight(param(1))]), where(scaled(X:num, Y:num), ['C' = 0]), where(set_to_constant(_:num, Y:num), ['C' = 0])]],
    [in(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(unload, 4, 4).
action_preserves(unload, ['fuel-used', at(param(2), param(3)), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(param(2)), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(param(1))]).
action_changes(unload, ['pkg-at'(param(1), param(3)), current_load(param(2)), in(param(1), param(2))]).
