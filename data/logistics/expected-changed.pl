% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/logistics/actions.pl data/logistics/states.pl; bk: bk/std.pl data/logistics/domain.pl
% refine: changed; atol: 1e-09; rtol: 1e-09; min-support: 1.0; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, effect_support/4)).
action_theory(drive, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['fuel-used', [increased(X:num, Y:num)]],
    [at(t1, l1), [toggled(X:bool, Y:bool)]],
    [at(t1, l2), [toggled(X:bool, Y:bool)]],
    [at(t1, l3), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [at(t2, l2), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [at(t2, l3), [toggled(X:bool, Y:bool)]],
    [at(t2, l4), [toggled(X:bool, Y:bool)]],
    [fuel(t1), [decreased(X:num, Y:num)]],
    [fuel(t2), [decreased(X:num, Y:num)]]
])).
action_observed(drive, 7, 7).
action_preserves(drive, [current_load(t1), current_load(t2), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(drive, ['fuel-used']).
effect_support(drive, 'fuel-used', 7, 7).
effect_support(drive, at(t1, l1), 3, 7).
effect_support(drive, at(t1, l2), 3, 7).
effect_support(drive, at(t1, l3), 2, 7).
effect_support(drive, at(t2, l2), 1, 7).
effect_support(drive, at(t2, l3), 3, 7).
effect_support(drive, at(t2, l4), 2, 7).
effect_support(drive, fuel(t1), 4, 7).
effect_support(drive, fuel(t2), 3, 7).

action_theory(load, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['pkg-at'(p1, l1), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    ['pkg-at'(p2, l3), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    ['pkg-at'(p3, l2), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [current_load(t1), [increased(X:num, Y:num)]],
    [current_load(t2), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 5])]],
    [in(p1, t1), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [in(p2, t2), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [in(p3, t1), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(load, 3, 3).
action_preserves(load, ['fuel-used', at(t1, l1), at(t2, l4), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(t1), fuel(t2), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(load, []).
effect_support(load, 'pkg-at'(p1, l1), 1, 3).
effect_support(load, 'pkg-at'(p2, l3), 1, 3).
effect_support(load, 'pkg-at'(p3, l2), 1, 3).
effect_support(load, current_load(t1), 2, 3).
effect_support(load, current_load(t2), 1, 3).
effect_support(load, in(p1, t1), 1, 3).
effect_support(load, in(p2, t2), 1, 3).
effect_support(load, in(p3, t1), 1, 3).

action_theory(refuel, [_P1:obj, _P2:obj], relation_is([
    [fuel(t1), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 10]), where(scaled(X:num, Y:num), ['C' = 1.76923077])]],
    [fuel(t2), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 10]), where(scaled(X:num, Y:num), ['C' = 4.33333333])]]
])).
action_observed(refuel, 3, 3).
action_preserves(refuel, ['fuel-used', at(t1, l1), at(t2, l4), current_load(t1), current_load(t2), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(refuel, []).
effect_support(refuel, fuel(t1), 1, 3).
effect_support(refuel, fuel(t2), 2, 3).

action_theory(unload, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['pkg-at'(p1, l3), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    ['pkg-at'(p1, l4), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    ['pkg-at'(p2, l2), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    ['pkg-at'(p3, l1), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [current_load(t1), [decreased(X:num, Y:num), where(scaled(X:num, Y:num), ['C' = 0])]],
    [current_load(t2), [decreased(X:num, Y:num), where(scaled(X:num, Y:num), ['C' = 0])]],
    [in(p1, t1), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [in(p1, t2), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [in(p2, t2), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [in(p3, t1), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(unload, 4, 4).
action_preserves(unload, ['fuel-used', at(t1, l1), at(t2, l4), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(t1), fuel(t2), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(unload, []).
effect_support(unload, 'pkg-at'(p1, l3), 1, 4).
effect_support(unload, 'pkg-at'(p1, l4), 1, 4).
effect_support(unload, 'pkg-at'(p2, l2), 1, 4).
effect_support(unload, 'pkg-at'(p3, l1), 1, 4).
effect_support(unload, current_load(t1), 2, 4).
effect_support(unload, current_load(t2), 2, 4).
effect_support(unload, in(p1, t1), 1, 4).
effect_support(unload, in(p1, t2), 1, 4).
effect_support(unload, in(p2, t2), 1, 4).
effect_support(unload, in(p3, t1), 1, 4).
