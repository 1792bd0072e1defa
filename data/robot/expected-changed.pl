% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/robot/actions.pl data/robot/states.pl; bk: bk/std.pl bk/robot.pl
% refine: changed; atol: 1e-09; rtol: 1e-09; min-support: 1.0; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, action_adds/2, action_deletes/2, effect_support/4)).
action_theory(drop, [_P1:obj], relation_is([
    [obj_grab/1, [released(_O:obj, none:obj)]],
    [obj_grab/2, [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [obj_num, [increased(X:num, Y:num), incremented(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 1]), where(scaled(X:num, Y:num), ['C' = 1.5]), where(set_to_constant(_:num, Y:num), ['C' = 3])]]
])).
action_observed(drop, 3, 3).
action_preserves(drop, [obj_pos(cup), obj_pos(obst), r_battery, r_orient, r_pos]).
action_changes(drop, [obj_grab/1, obj_grab/2, obj_num]).
action_adds(drop, [obj_pos(param(1))]).
effect_support(drop, obj_grab/1, 3, 3).
effect_support(drop, obj_grab/2, 3, 3).
effect_support(drop, obj_num, 3, 3).
effect_support(drop, obj_pos(param(1)), 3, 3).

action_theory(grab, [P1:obj], relation_is([
    [obj_grab/1, [acquired(none:obj, O:obj), obj_set_to(_:obj, P1:obj, O:obj)]],
    [obj_grab/2, [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [obj_num, [decreased(X:num, Y:num), decremented(X:num, Y:num), where(offset(X:num, Y:num), ['C' = -1]), where(scaled(X:num, Y:num), ['C' = 0.666666667]), where(set_to_constant(_:num, Y:num), ['C' = 2])]]
])).
action_observed(grab, 3, 3).
action_preserves(grab, [obj_pos(cup), obj_pos(obst), r_battery, r_orient, r_pos]).
action_changes(grab, [obj_grab/1, obj_grab/2, obj_num]).
action_deletes(grab, [obj_pos(param(1))]).
effect_support(grab, obj_grab/1, 3, 3).
effect_support(grab, obj_grab/2, 3, 3).
effect_support(grab, obj_num, 3, 3).
effect_support(grab, obj_pos(param(1)), 3, 3).

action_theory(move_forward, [P1:dist], relation_is([
    [r_battery, [decreased(X:num, Y:num), sub_from(X:num, P1:dist, Z:num), where(scaled_add(X:num, P1:dist, Z:num), ['C' = -1])]],
    [r_pos, [moved_along_x([X1, Y]:pos, [X2, Y]:pos), where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])]]
])).
action_observed(move_forward, 12, 12).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(cup), obj_pos(obst), r_orient]).
action_changes(move_forward, [r_battery, r_pos]).
effect_support(move_forward, r_battery, 12, 12).
effect_support(move_forward, r_pos, 12, 12).

action_theory(recharge, [], relation_is([
    [r_battery, [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 20]), where(scaled_feature(X:num, Y:num), ['C' = 10, 'F' = obj_num])]]
])).
action_observed(recharge, 2, 2).
action_preserves(recharge, [obj_grab/1, obj_grab/2, obj_num, obj_pos(cup), obj_pos(obst), r_orient, r_pos]).
action_changes(recharge, [r_battery]).
effect_support(recharge, r_battery, 2, 2).

action_theory(turn_left, [P1:angle], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle), where(rotated(A:angle, B:angle), ['C' = 90])]]
])).
action_observed(turn_left, 6, 6).
action_preserves(turn_left, [obj_grab/1, obj_grab/2, obj_num, obj_pos(cup), obj_pos(obst), r_battery, r_pos]).
action_changes(turn_left, [r_orient]).
effect_support(turn_left, r_orient, 6, 6).

action_theory(wait, [], relation_is([])).
action_observed(wait, 2, 2).
action_preserves(wait, [obj_grab/1, obj_grab/2, obj_num, obj_pos(ball), obj_pos(cup), obj_pos(obst), r_battery, r_orient, r_pos]).
action_changes(wait, []).
