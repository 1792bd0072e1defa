% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/blocked/actions.pl data/blocked/states.pl; bk: bk/std.pl bk/robot.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
action_theory(move_forward, [_P1:dist], relation_is([])).
action_observed(move_forward, 7, 7).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(box), r_orient]).
action_changes(move_forward, []).

action_theory(turn_left, [P1:angle], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle), rotated_by_neg(A:angle, P1:angle, B:angle), where(rotated(A:angle, B:angle), ['C' = 180])]]
])).
action_observed(turn_left, 2, 2).
action_preserves(turn_left, [obj_grab/1, obj_grab/2, obj_num, obj_pos(box), r_battery, r_pos]).
action_changes(turn_left, [r_orient]).
