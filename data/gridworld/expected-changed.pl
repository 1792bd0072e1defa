% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/gridworld/actions.pl data/gridworld/states.pl; bk: bk/std.pl bk/robot.pl bk/gridworld.pl
% refine: changed; atol: 1e-09; rtol: 1e-09; min-support: 1.0; max-steps: 100000; conditions: max-tests 2
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, action_when/3, action_requires/2, effect_support/4)).
action_theory(move_forward, [P1:dist], relation_is([
    [r_battery, [decreased(X:num, Y:num), sub_from(X:num, P1:dist, Z:num), where(scaled_add(X:num, P1:dist, Z:num), ['C' = -1])]],
    [r_pos, [moved_along_x([X1, Y]:pos, [X2, Y]:pos), where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])]]
])).
action_observed(move_forward, 13, 13).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(box), r_orient, wall_x]).
action_changes(move_forward, []).
action_when(move_forward, r_battery, [clear_ahead(r_pos)]).
action_when(move_forward, r_pos, [clear_ahead(r_pos)]).
action_requires(move_forward, [30 * r_battery - r_orient >= 1320, 36 * r_battery + r_orient =< 2160, obj_grab/1 = none, obj_grab/2 = 0, obj_num = 1, r_orient =< 180, r_orient >= 0, wall_x = 11]).
effect_support(move_forward, r_battery, 9, 13).
effect_support(move_forward, r_pos, 9, 13).

action_theory(turn_left, [P1:angle], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle), rotated_by_neg(A:angle, P1:angle, B:angle), where(rotated(A:angle, B:angle), ['C' = 180])]]
])).
action_observed(turn_left, 4, 4).
action_preserves(turn_left, [obj_grab/1, obj_grab/2, obj_num, obj_pos(box), r_battery, r_pos, wall_x]).
action_changes(turn_left, [r_orient]).
action_requires(turn_left, [45 * r_battery + r_orient >= 2250, 60 * r_battery + r_orient =< 3300, obj_grab/1 = none, obj_grab/2 = 0, obj_num = 1, r_orient =< 180, r_orient >= 0, wall_x = 11]).
effect_support(turn_left, r_orient, 4, 4).
