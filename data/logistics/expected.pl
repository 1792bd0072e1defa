% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/logistics/actions.pl data/logistics/states.pl; bk: bk/std.pl data/logistics/domain.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
action_theory(drive, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['fuel-used', [increased(_X:num, _Y:num)]]
])).
action_observed(drive, 7, 7).
action_preserves(drive, [current_load(t1), current_load(t2), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(drive, ['fuel-used']).

action_theory(load, [_P1:obj, _P2:obj, _P3:obj], relation_is([])).
action_observed(load, 3, 3).
action_preserves(load, ['fuel-used', at(t1, l1), at(t2, l4), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(t1), fuel(t2), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(load, []).

action_theory(refuel, [_P1:obj, _P2:obj], relation_is([])).
action_observed(refuel, 3, 3).
action_preserves(refuel, ['fuel-used', at(t1, l1), at(t2, l4), current_load(t1), current_load(t2), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(refuel, []).

action_theory(unload, [_P1:obj, _P2:obj, _P3:obj], relation_is([])).
action_observed(unload, 4, 4).
action_preserves(unload, ['fuel-used', at(t1, l1), at(t2, l4), distance(l1, l2), distance(l1, l3), distance(l2, l1), distance(l2, l3), distance(l3, l1), distance(l3, l2), distance(l3, l4), distance(l4, l3), fuel(t1), fuel(t2), road(l1, l2), road(l1, l3), road(l2, l1), road(l2, l3), road(l3, l1), road(l3, l2), road(l3, l4), road(l4, l3), weight(p1), weight(p2), weight(p3)]).
action_changes(unload, []).
