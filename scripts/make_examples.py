#!/usr/bin/env python3
"""Writes the stlpy-derived belief-space examples in specs/examples/ (constant and
state-dependent noise variants). Run from the repository root; the specs are committed, this
script only documents how they were made and keeps the variants consistent."""
import os



def double_integrator(noise, x0, y0, disturbance='0.0001, 0.0001, 0.0004, 0.0004',
                      covariance='0.01, 0.01, 0.0001, 0.0001'):
    """The system, initial belief and eps shared by every generated example (also by
    scripts/make_proof_examples.py): the 2-D double integrator in a 10 x 10 workspace."""
    return f'''system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {{diagonal: [{disturbance}]}}
  noise: {noise}
  input_bounds: {{lower: [-1, -1], upper: [1, 1]}}
  state_bounds: {{lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}}

initial:
  mean: [{x0}, {y0}, 0, 0]
  covariance: {{diagonal: [{covariance}]}}

eps: 0.05
'''


HEADER = '''# {title}
# Belief-space version of the stlpy benchmark scenario "{stlpy}" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# {hard}
# Noise: {noise_text}
name: {name}
description: >
  {desc}

{system}
predicates:
{preds}
formula: "{formula}"

solver:
  time_limit: 30
'''
CONST = ('{diagonal: [0.01, 0.01]}', 'constant, position variance 0.01 (sd 0.1).')
ACTIVE = ('{diagonal: ["min(0.25, 0.0004 + (px - BX)^2 / 16)", "min(0.25, 0.0004 + (px - BX)^2 / 16)"]}',
          'state dependent: a beacon line at px = BX localizes well (variance 0.0004 there); '
          'elsewhere the variance grows with the distance, up to 0.25 (sd 0.5).')


def box(name, x1, x2, y1, y2):
    return f'  {name}: {{box: {{px: [{x1}, {x2}], py: [{y1}, {y2}]}}}}'


SCENARIOS = {
    'reach_avoid': dict(
        stlpy='ReachAvoid', title='Reach-avoid: reach the goal without touching the obstacle.',
        hard='Hard: the obstacle sits between the start and the goal, so the path must bend around it.',
        desc='Avoid the obstacle until the goal is reached.', x0=1.0, y0=2.0, bx=7.5,
        preds=[box('obstacle', 3, 5, 4, 6), box('goal', 7, 8, 8, 9)],
        formula='!obstacle U goal'),
    'either_or': dict(
        stlpy='EitherOr', title='Either-or: visit one of two targets, then stay at the goal.',
        hard='Hard: a disjunction (two ways to satisfy the task) and a loop at the end.',
        desc='Visit target1 or target2, avoid the obstacle always, and finally stay at the goal.',
        x0=2.0, y0=2.0, bx=7.5,
        preds=[box('obstacle', 3, 5, 4, 6), box('target1', 1, 2.5, 6, 7.5),
               box('target2', 6, 7.5, 1, 2.5), box('goal', 7, 8.5, 7.5, 9)],
        formula='G !obstacle & F (target1 | target2) & F G goal'),
    'narrow_passage': dict(
        stlpy='NarrowPassage', title='Narrow passage: squeeze between two obstacles to the goal.',
        hard='Hard: the gap between the two parts of the wall is 1.0 wide, so the belief must be certain enough to pass.',
        desc='Reach a goal behind a wall with one narrow gap, avoiding both parts of the wall.',
        x0=1.0, y0=1.0, bx=5.0,
        preds=[box('wall1', 4.5, 5.5, 0, 4.5), box('wall2', 4.5, 5.5, 5.5, 10), box('goal', 8, 9, 8, 9)],
        formula='G (!wall1 & !wall2) & F G goal'),
    'multi_target': dict(
        stlpy='MultiTarget', title='Multi-target: visit one target of each of three groups, then stay home.',
        hard='Hard: 2^3 combinations of targets, in any order, with an obstacle in the middle.',
        desc='For each group, visit at least one of its targets; avoid the obstacle; end at home.',
        x0=1.0, y0=1.0, bx=5.0,
        preds=[box('obstacle', 4, 6, 4, 6), box('a1', 1, 2, 7, 8), box('a2', 8, 9, 1, 2),
               box('b1', 4.5, 5.5, 8, 9), box('b2', 8, 9, 4.5, 5.5), box('c1', 1, 2, 4.5, 5.5),
               box('c2', 7.5, 8.5, 7.5, 8.5), box('home', 0.5, 1.5, 0.5, 1.5)],
        formula='G !obstacle & F (a1 | a2) & F (b1 | b2) & F (c1 | c2) & F G home'),
    'door_puzzle': dict(
        stlpy='DoorPuzzle', title='Door puzzle: pick up each key before passing its door.',
        hard='Hard: the order matters (key1 before door1, key2 before door2), and the keys lie off the straight path.',
        desc='The goal is behind two doors; a door may be entered only after its key was visited.',
        x0=1.0, y0=1.0, bx=5.0,
        preds=[box('door1', 3, 4, 0, 10), box('door2', 6, 7, 0, 10), box('key1', 1, 2, 8, 9),
               box('key2', 4.5, 5.5, 1, 2), box('goal', 8, 9, 4.5, 5.5)],
        formula='(!door1 U key1) & (!door2 U key2) & F G goal'),
    'stepping_stones': dict(
        stlpy='SteppingStones', title='Stepping stones: stay on the stones until the goal.',
        hard='Hard: the run may only move over a chain of small, overlapping stones; every step must be certainly on one.',
        desc='Move from the start to the goal staying on the stones all the way.',
        x0=1.0, y0=1.0, bx=5.0,
        preds=[box('s1', 0.3, 2.3, 0.3, 2.3), box('s2', 1.8, 3.8, 1.5, 3.5), box('s3', 3.3, 5.3, 2.7, 4.7),
               box('s4', 4.8, 6.8, 3.9, 5.9), box('s5', 6.3, 8.3, 5.1, 7.1), box('goal', 7.8, 9.3, 6.6, 8.1)],
        formula='(s1 | s2 | s3 | s4 | s5) U goal'),
}

if __name__ == '__main__':
    out_dir = os.path.join('specs', 'examples')
    os.makedirs(out_dir, exist_ok=True)
    for key, s in SCENARIOS.items():
        for suffix, (noise, text) in (('', CONST), ('_active', ACTIVE)):
            bx = str(s['bx'])
            text = HEADER.format(
                title=s['title'], stlpy=s['stlpy'], hard=s['hard'], noise_text=text.replace('BX', bx),
                name=key.replace('_', '-') + suffix.replace('_', '-'), desc=s['desc'],
                system=double_integrator(noise.replace('BX', bx), s['x0'], s['y0']), preds='\n'.join(s['preds']),
                formula=s['formula'])
            with open(os.path.join(out_dir, key + suffix + '.yaml'), 'w') as f:
                f.write(text)
