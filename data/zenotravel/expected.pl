% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/zenotravel/actions.pl data/zenotravel/states.pl; bk: bk/std.pl data/zenotravel/domain.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
action_theory(board, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    [at(param(1), param(3)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [in(param(1), param(2)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [onboard(param(2)), [increased(X:num, Y:num), incremented(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 1])]]
])).
action_observed(board, 20, 20).
action_preserves(board, ['fast-burn'(param(2)), 'slow-burn'(param(2)), 'total-fuel-used', 'zoom-limit'(param(2)), at(param(2), param(3)), capacity(param(2)), distance(c1, c2), distance(c1, c3), distance(c2, c1), distance(c2, c3), distance(c3, c1), distance(c3, c2), distance(param(3), param(3)), fuel(param(2))]).
action_changes(board, [at(param(1), param(3)), in(param(1), param(2)), onboard(param(2))]).

action_theory(debark, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [in(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [onboard(param(2)), [decreased(X:num, Y:num), decremented(X:num, Y:num), where(offset(X:num, Y:num), ['C' = -1])]]
])).
action_observed(debark, 17, 17).
action_preserves(debark, ['fast-burn'(param(2)), 'slow-burn'(param(2)), 'total-fuel-used', 'zoom-limit'(param(2)), at(param(2), param(3)), capacity(param(2)), distance(c1, c2), distance(c1, c3), distance(c2, c1), distance(c2, c3), distance(c3, c1), distance(c3, c2), distance(param(3), param(3)), fuel(param(2))]).
action_changes(debark, [at(param(1), param(3)), in(param(1), param(2)), onboard(param(2))]).

action_theory(fly, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['total-fuel-used', [increased(X:num, Y:num), where(plus_product(X:num, Y:num), ['F1' = 'slow-burn'(param(1)), 'F2' = distance(param(2), param(3))]), where(plus_product(X:num, Y:num), ['F1' = 'slow-burn'(param(1)), 'F2' = distance(param(3), param(2))]), where(plus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = 'slow-burn'(param(1))]), where(plus_product(X:num, Y:num), ['F1' = distance(param(3), param(2)), 'F2' = 'slow-burn'(param(1))])]],
    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [fuel(param(1)), [decreased(X:num, Y:num), where(minus_product(X:num, Y:num), ['F1' = 'slow-burn'(param(1)), 'F2' = distance(param(2), param(3))]), where(minus_product(X:num, Y:num), ['F1' = 'slow-burn'(param(1)), 'F2' = distance(param(3), param(2))]), where(minus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = 'slow-burn'(param(1))]), where(minus_product(X:num, Y:num), ['F1' = distance(param(3), param(2)), 'F2' = 'slow-burn'(param(1))])]]
])).
action_observed(fly, 68, 68).
action_preserves(fly, ['fast-burn'(param(1)), 'slow-burn'(param(1)), 'zoom-limit'(param(1)), capacity(param(1)), distance(param(2), param(2)), distance(param(2), param(3)), distance(param(3), param(2)), distance(param(3), param(3)), onboard(param(1))]).
action_changes(fly, ['total-fuel-used', at(param(1), param(2)), at(param(1), param(3)), fuel(param(1))]).

action_theory(refuel, [_P1:obj, _P2:obj], relation_is([
    [fuel(param(1)), [increased(_X:num, Y:num), where(set_to_feature(_:num, Y:num), ['F' = capacity(param(1))])]]
])).
action_observed(refuel, 27, 27).
action_preserves(refuel, ['fast-burn'(param(1)), 'slow-burn'(param(1)), 'total-fuel-used', 'zoom-limit'(param(1)), at(param(1), param(2)), capacity(param(1)), distance(c1, c2), distance(c1, c3), distance(c2, c1), distance(c2, c3), distance(c3, c1), distance(c3, c2), distance(param(2), param(2)), onboard(param(1))]).
action_changes(refuel, [fuel(param(1))]).

action_theory(zoom, [_P1:obj, _P2:obj, _P3:obj], relation_is([
    ['total-fuel-used', [increased(X:num, Y:num), where(plus_product(X:num, Y:num), ['F1' = 'fast-burn'(param(1)), 'F2' = distance(param(2), param(3))]), where(plus_product(X:num, Y:num), ['F1' = 'fast-burn'(param(1)), 'F2' = distance(param(3), param(2))]), where(plus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = 'fast-burn'(param(1))]), where(plus_product(X:num, Y:num), ['F1' = distance(param(3), param(2)), 'F2' = 'fast-burn'(param(1))])]],
    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [fuel(param(1)), [decreased(X:num, Y:num), where(minus_product(X:num, Y:num), ['F1' = 'fast-burn'(param(1)), 'F2' = distance(param(2), param(3))]), where(minus_product(X:num, Y:num), ['F1' = 'fast-burn'(param(1)), 'F2' = distance(param(3), param(2))]), where(minus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = 'fast-burn'(param(1))]), where(minus_product(X:num, Y:num), ['F1' = distance(param(3), param(2)), 'F2' = 'fast-burn'(param(1))])]]
])).
action_observed(zoom, 48, 48).
action_preserves(zoom, ['fast-burn'(param(1)), 'slow-burn'(param(1)), 'zoom-limit'(param(1)), capacity(param(1)), distance(param(2), param(2)), distance(param(2), param(3)), distance(param(3), param(2)), distance(param(3), param(3)), onboard(param(1))]).
action_changes(zoom, ['total-fuel-used', at(param(1), param(2)), at(param(1), param(3)), fuel(param(1))]).
