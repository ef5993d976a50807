#!/usr/bin/env python3
"""Writes the stlpy family with its time bounds (issue 27 item 6): specs/examples/stlpy_*.yaml
(deterministic and belief versions) and the held-out variants benchmarks/specs/stlpy/untuned/.
Run from the repository root; the specs are committed, this script documents how they were made
and keeps the two versions of a scenario consistent.

The scenarios follow stlpy's benchmarks (Kurtz & Lin, github.com/vincekurtz/stlpy,
stlpy/benchmarks/*.py and the examples/ that set their parameters). stlpy's source was not
available offline when these were written: the geometry, bounds and horizons are as recalled,
and each spec's header says which parts are stlpy's and which are ours (RandomMultitarget and
SteppingStones draw their boxes at random; here the boxes are fixed). The formulas are
written in our syntax (spec-format.md 1.2, "Time bounds"), not copied.

System: stlpy's DoubleIntegrator(2), one step per time unit: p += v, v += u (the input does not
enter the position in the same step), |u| <= 0.5, |v| <= 1, positions in the workspace (the
bounds stlpy's examples add with AddControlBounds / AddStateBounds).

- deterministic (`stlpy_<name>.yaml`): zero disturbance and initial covariance, so every
  covariance is zero and each chance atom is its mean constraint (the loader requires a positive
  definite sensor noise; with zero covariances it has no effect);
- belief (`stlpy_<name>_belief.yaml`): disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), a position
  sensor of variance 0.01 (sd 0.1), initial position variance 0.01, eps 0.05 (q = 1.645). The
  position sd is 0.1 at step 0, about 0.06 at step 2 and stays at most 0.07 (constant noise: the
  same for every plan), so every box is shrunk (or an obstacle grown) by at most 0.165 at step
  0 and 0.115 after step 1.
"""
import os

SYSTEM = '''system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 1
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {{diagonal: [{dist}]}}
  noise: {{diagonal: [0.01, 0.01]}}
  input_bounds: {{lower: [-0.5, -0.5], upper: [0.5, 0.5]}}
  state_bounds: {{lower: [0, 0, -1, -1], upper: [{xmax}, {ymax}, 1, 1]}}

initial:
  mean: [{x0}, {y0}, 0, 0]
  covariance: {{diagonal: [{cov}]}}

eps: 0.05
'''
DET = dict(dist='0, 0, 0, 0', cov='0, 0, 0, 0')
BELIEF = dict(dist='0.0001, 0.0001, 0.0004, 0.0004', cov='0.01, 0.01, 0.0001, 0.0001')
NOISE_TEXT = {
    'det': 'deterministic: zero disturbance and initial covariance (every covariance is 0, the chance\n'
           '# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).',
    'belief': 'belief: disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), position sensor variance 0.01, initial\n'
              '# position variance 0.01, eps 0.05: position sd 0.1 at step 0, at most 0.07 after step 1.',
}


def box(name, b):
    x1, x2, y1, y2 = b
    return '  %s: {box: {px: [%g, %g], py: [%g, %g]}}' % (name, x1, x2, y1, y2)


def spec_text(s, version):
    preds = '\n'.join(box(n, b) for n, b in s['boxes'])
    header = '\n'.join('# ' + line for line in s['header'].strip().split('\n'))
    return '''{header}
# Version: {noise_text}
name: {name}
description: >
  {desc}

{system}
predicates:
{preds}
formula: "{formula}"

solver:
  time_limit: 30
'''.format(header=header, noise_text=NOISE_TEXT[version],
           name=s['name'].replace('_', '-') + ('-belief' if version == 'belief' else ''),
           desc=s['desc'],
           system=SYSTEM.format(xmax=s.get('xmax', 10), ymax=s.get('ymax', 10), x0=s['x0'][0], y0=s['x0'][1],
                                **(DET if version == 'det' else BELIEF)),
           preds=preds, formula=s['formula'])


def reach_avoid(name, goal, obstacle, T, x0, origin):
    return dict(
        name=name, x0=x0, boxes=[('obstacle', obstacle), ('goal', goal)],
        formula='G[0,%d] !obstacle & F[0,%d] goal' % (T, T),
        desc='Avoid the obstacle at every step up to %d and reach the goal by step %d.' % (T, T),
        header='''%s
stlpy: ReachAvoid(goal_bounds, obstacle_bounds, T): not_at_obstacle.always(0, T) &
at_goal.eventually(0, T), on DoubleIntegrator(2) (p += v, v += u), |u| <= 0.5, |v| <= 1,
positions in [0, 10]^2 (stlpy's README example).
Parameters: goal %s, obstacle %s (xmin, xmax, ymin, ymax), T = %d, x0 = (%g, %g, 0, 0).''' % (
            origin, goal, obstacle, T, x0[0], x0[1]))


def either_or(name, goal, t1, t2, obstacle, T, dwell, x0, origin):
    return dict(
        name=name, x0=x0, boxes=[('obstacle', obstacle), ('target1', t1), ('target2', t2), ('goal', goal)],
        formula='F[0,%d] (G[0,%d] target1 | G[0,%d] target2) & G[0,%d] !obstacle & F[0,%d] goal' % (
            T - dwell, dwell, dwell, T, T),
        desc='Stay %d steps in target1 or in target2 (starting by step %d), avoid the obstacle up to step %d, '
             'and reach the goal by step %d.' % (dwell, T - dwell, T, T),
        header='''%s
stlpy: EitherOr(goal, target_one, target_two, obstacle, T_dwell, T): at_either_target.eventually(0,
T - T_dwell) with at_target_i = inside(target_i).always(0, T_dwell), & not_at_obstacle.always(0, T)
& at_goal.eventually(0, T), on DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2.
Parameters: goal %s, target_one %s, target_two %s, obstacle %s, T = %d, T_dwell = %d,
x0 = (%g, %g, 0, 0).''' % (origin, goal, t1, t2, obstacle, T, dwell, x0[0], x0[1]))


def narrow_passage(name, goals, obstacles, T, x0, origin):
    boxes = [('obstacle%d' % (i + 1), b) for i, b in enumerate(obstacles)] + \
            [('goal%d' % (i + 1), b) for i, b in enumerate(goals)]
    avoid = ' & '.join('!obstacle%d' % (i + 1) for i in range(len(obstacles)))
    reach = ' | '.join('goal%d' % (i + 1) for i in range(len(goals)))
    return dict(
        name=name, x0=x0, boxes=boxes, formula='G[0,%d] (%s) & F[0,%d] (%s)' % (T, avoid, T, reach),
        desc='Reach one of the goals by step %d, through the narrow gaps between the obstacles.' % T,
        header='''%s
stlpy: NarrowPassage(T): at_any_goal.eventually(0, T) & obstacle_avoidance.always(0, T), on
DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2.
Parameters: goals %s, obstacles %s, T = %d, x0 = (%g, %g, 0, 0).''' % (
            origin, ', '.join(map(str, goals)), ', '.join(map(str, obstacles)), T, x0[0], x0[1]))


def multi_target(name, obstacles, groups, T, x0, origin):
    boxes = [('obstacle%d' % (i + 1), b) for i, b in enumerate(obstacles)]
    parts = ['G[0,%d] (%s)' % (T, ' & '.join('!obstacle%d' % (i + 1) for i in range(len(obstacles))))]
    for g, targets in enumerate(groups):
        letter = 'abcdefgh'[g]
        boxes += [('%s%d' % (letter, i + 1), b) for i, b in enumerate(targets)]
        parts.append('F[0,%d] (%s)' % (T, ' | '.join('%s%d' % (letter, i + 1) for i in range(len(targets)))))
    return dict(
        name=name, x0=x0, boxes=boxes, formula=' & '.join(parts),
        desc='By step %d, visit at least one target of each of %d groups; avoid the obstacles.' % (T, len(groups)),
        header='''%s
stlpy: RandomMultitarget(num_obstacles, num_groups, targets_per_group, T): obstacle avoidance
always(0, T) & for every group, (one of its targets).eventually(0, T), on DoubleIntegrator(2),
|u| <= 0.5, |v| <= 1, positions in [0, 10]^2. stlpy draws the boxes at random; here they are fixed.
Parameters: %d obstacle(s), %d groups of %d targets, T = %d, x0 = (%g, %g, 0, 0).''' % (
            origin, len(obstacles), len(groups), len(groups[0]), T, x0[0], x0[1]))


# stlpy's DoorPuzzle geometry (as recalled): a 15 x 20 workspace, walls leaving four rooms on
# the left and a corridor (y 8..12) to the goal on the right, doors across the corridor.
DOOR_WALLS = [(8, 15, 0, 8), (8, 15, 12, 20), (3.5, 5, 0, 8), (3.5, 5, 12, 20)]
DOORS = [(12.8, 14, 7.99, 12.01), (11.5, 12.7, 7.99, 12.01), (10.2, 11.4, 7.99, 12.01), (8.9, 10.1, 7.99, 12.01)]
KEYS = [(1, 2, 1, 2), (1, 2, 17, 18), (6, 7, 17, 18), (6, 7, 1, 2)]
DOOR_GOAL = (14.1, 14.9, 8.1, 11.9)


def door_puzzle(name, pairs, T, x0, origin):
    boxes = [('wall%d' % (i + 1), b) for i, b in enumerate(DOOR_WALLS)]
    boxes += [('door%d' % (i + 1), DOORS[i]) for i in range(pairs)]
    boxes += [('key%d' % (i + 1), KEYS[i]) for i in range(pairs)]
    boxes.append(('goal', DOOR_GOAL))
    parts = ['G[0,%d] (%s)' % (T, ' & '.join('!wall%d' % (i + 1) for i in range(len(DOOR_WALLS)))),
             'F[0,%d] goal' % T] + ['(!door%d U[0,%d] key%d)' % (i + 1, T, i + 1) for i in range(pairs)]
    return dict(
        name=name, x0=x0, boxes=boxes, formula=' & '.join(parts), xmax=15, ymax=20,
        desc='Reach the goal behind %d doors by step %d; a door may be entered only after its key.' % (pairs, T),
        header='''%s
stlpy: DoorPuzzle(T, N): obstacle_avoidance.always(0, T) & at_goal.eventually(0, T) & for each of
the N key/door pairs no_door_i.until(key_i, 0, T), on DoubleIntegrator(2), |u| <= 0.5, |v| <= 1,
positions in [0, 15] x [0, 20]. The walls reach the workspace's edge (stlpy's go 0.01 past it).
Parameters: N = %d, T = %d, x0 = (%g, %g, 0, 0).''' % (origin, pairs, T, x0[0], x0[1]))


def stepping_stones(name, stones, goal, T, x0, origin):
    boxes = [('stone%d' % (i + 1), b) for i, b in enumerate(stones)] + [('goal', goal)]
    on = ' | '.join(['stone%d' % (i + 1) for i in range(len(stones))] + ['goal'])
    return dict(
        name=name, x0=x0, boxes=boxes, formula='G[0,%d] (%s) & F[0,%d] goal' % (T, on, T),
        desc='Be on a stone at every step up to %d (the positions are one step apart, the run may jump '
             'the gaps) and reach the goal stone by step %d.' % (T, T),
        header='''%s
stlpy: SteppingStones(num_stones, T): on_any_stone.always(0, T) & at_goal.eventually(0, T), on
DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2. stlpy draws the stones at random;
here they are fixed: %d stones of %s, the goal stone %s.
Parameters: T = %d, x0 = (%g, %g, 0, 0).''' % (
            origin, len(stones), 'about 1 x 1', goal, T, x0[0], x0[1]))


ORIGIN = 'Translation of the stlpy benchmark scenario "%s" (Kurtz & Lin) with its time bounds (spec v1.2).'
HELD_OUT = ('Held-out variant of stlpy\'s "%s" with other geometry and bounds (issue 27 item 6):\n'
            'written before the solver was run on it, never tuned on.')

# A chain of 1 x 1 stones 0.4 to 0.6 apart from the start (1, 1) to the goal, with two side
# stones (a dead end); the reference MILP reaches the goal in 10 steps at best (11 in the belief version).
STONES = [(0.5, 1.5, 0.5, 1.5), (2, 3, 0.8, 1.8), (3.5, 4.5, 1.5, 2.5), (4.9, 5.9, 2.5, 3.5),
          (5.5, 6.5, 4, 5), (6.8, 7.8, 5.2, 6.2), (2.5, 3.5, 3, 4), (1.2, 2.2, 4.5, 5.5)]
STONES_GOAL = (7.5, 8.5, 6.7, 7.7)

EXAMPLES = {
    'reach_avoid': reach_avoid('stlpy_reach_avoid', (7, 8, 8, 9), (3, 5, 4, 6), 15, (1, 2),
                               ORIGIN % 'ReachAvoid'),
    'either_or': either_or('stlpy_either_or', (7, 8, 8, 9), (1, 2, 6, 7), (7, 8, 4.5, 5.5), (3, 5, 4, 6),
                           20, 5, (2, 2), ORIGIN % 'EitherOr'),
    'narrow_passage': narrow_passage('stlpy_narrow_passage', [(7, 8, 8, 9), (9.5, 10.5, 1, 2)],
                                     [(2, 5, 4, 6), (5.5, 9, 3.8, 5.7), (4.6, 8, 0.5, 3.5), (2.2, 4.4, 6.4, 11)],
                                     25, (1, 2), ORIGIN % 'NarrowPassage'),
    'multi_target': multi_target('stlpy_multi_target', [(4, 6, 4, 6)],
                                 [[(1, 2, 7, 8), (8, 9, 1, 2)], [(4.5, 5.5, 8, 9), (8, 9, 4.5, 5.5)],
                                  [(1, 2, 4.5, 5.5), (7.5, 8.5, 7.5, 8.5)]], 25, (1, 1), ORIGIN % 'RandomMultitarget'),
    'door_puzzle': door_puzzle('stlpy_door_puzzle', 2, 60, (6, 10), ORIGIN % 'DoorPuzzle'),
    'stepping_stones': stepping_stones('stlpy_stepping_stones', STONES, STONES_GOAL, 20, (1, 1),
                                       ORIGIN % 'SteppingStones'),
}

# Held out: other geometry, bounds and horizons; (scenario, version).
UNTUNED = {
    'reach_avoid_shifted': (reach_avoid('stlpy_reach_avoid_shifted', (8, 9, 1.5, 2.5), (4, 6, 2, 7), 14, (1, 6),
                                        HELD_OUT % 'ReachAvoid'), 'det'),
    'either_or_tight': (either_or('stlpy_either_or_tight', (1, 2, 8, 9), (6, 7, 6, 7), (2, 3, 1, 2), (3.5, 5.5, 3.5, 5.5),
                                  18, 3, (8, 2), HELD_OUT % 'EitherOr'), 'belief'),
    'narrow_passage_t20': (narrow_passage('stlpy_narrow_passage_t20', [(8, 9, 7, 8), (0.5, 1.5, 8.5, 9.5)],
                                          [(3, 4.5, 0, 6.5), (5, 9.5, 3, 4), (3, 7, 7, 7.6), (6, 10, 5, 6.2)],
                                          20, (1, 1), HELD_OUT % 'NarrowPassage'), 'det'),
    'multi_target_4groups': (multi_target('stlpy_multi_target_4groups', [(3, 4, 3, 7), (6, 7, 3, 7)],
                                          [[(1, 2, 8, 9), (8, 9, 8, 9)], [(4.5, 5.5, 4.5, 5.5), (8.5, 9.5, 0.5, 1.5)],
                                           [(4.5, 5.5, 0.5, 1.5), (0.5, 1.5, 4.5, 5.5)], [(7.5, 8.5, 4.5, 5.5), (4.5, 5.5, 8.5, 9.5)]],
                                          35, (1, 1), HELD_OUT % 'RandomMultitarget'), 'belief'),
    'door_puzzle_one': (door_puzzle('stlpy_door_puzzle_one', 1, 40, (6, 1), HELD_OUT % 'DoorPuzzle'), 'det'),
    'stepping_stones_sparse': (stepping_stones('stlpy_stepping_stones_sparse',
                                               [(0.5, 1.5, 8.5, 9.5), (2, 2.8, 7.8, 8.6), (3.3, 4.1, 6.6, 7.4), (4.6, 5.4, 5.4, 6.2),
                                                (5.9, 6.7, 4.2, 5), (7.2, 8, 3, 3.8), (2.2, 3.0, 5.0, 5.8)],
                                               (8.5, 9.3, 1.8, 2.6), 16, (1, 9), HELD_OUT % 'SteppingStones'), 'belief'),
}


def main():
    for key, s in EXAMPLES.items():
        for version, suffix in (('det', ''), ('belief', '_belief')):
            with open(os.path.join('specs', 'examples', 'stlpy_%s%s.yaml' % (key, suffix)), 'w') as f:
                f.write(spec_text(s, version))
    out = os.path.join('benchmarks', 'specs', 'stlpy', 'untuned')
    os.makedirs(out, exist_ok=True)
    for key, (s, version) in UNTUNED.items():
        with open(os.path.join(out, 'stlpy_%s%s.yaml' % (key, '_belief' if version == 'belief' else '')), 'w') as f:
            f.write(spec_text(s, version))


if __name__ == '__main__':
    main()
