#!/usr/bin/env python3
"""Sanity check of the shipped MIT Humanoid URDFs (independent of the C++ loader; python3 standard library only).

Checks: one root link "torso", the required revolute joints in the required order, every revolute joint has a full
<limit>, every link with mass has a positive-definite inertia that satisfies the triangle inequality, no padded
numbers (urdfdom zeroes an inertia whose attributes carry spaces), the toe/heel and *_contact links are massless.
Prints total mass, CoM at q = 0 (torso frame) and the sole height below the torso origin at q = 0.

Usage: python3 models/robots/check_robot_models.py [URDF ...]   (default: both shipped models). Exit 1 on a failure.
"""
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

LEGS = ['right_hip_yaw', 'right_hip_abad', 'right_hip_pitch', 'right_knee', 'right_ankle',
        'left_hip_yaw', 'left_hip_abad', 'left_hip_pitch', 'left_knee', 'left_ankle']
ARMS_16 = ['right_shoulder_pitch', 'right_shoulder_abad', 'right_elbow',
           'left_shoulder_pitch', 'left_shoulder_abad', 'left_elbow']
ARMS_18 = ['right_shoulder_pitch', 'right_shoulder_abad', 'right_shoulder_yaw', 'right_elbow',
           'left_shoulder_pitch', 'left_shoulder_abad', 'left_shoulder_yaw', 'left_elbow']
FOOT_CONTACTS = ['right_toe', 'right_heel', 'left_toe', 'left_heel']
EXPECTED_JOINTS = {'mit_humanoid.urdf': LEGS + ARMS_16, 'mit_humanoid_18dof.urdf': LEGS + ARMS_18}
# Relative tolerance for the triangle inequality: the source figures carry 5 significant digits.
TRIANGLE_TOL = 1e-9


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return mat_mul(rz, mat_mul(ry, rx))   # URDF: fixed-axis roll, pitch, yaw


def sym_eigenvalues(m):
    """Eigenvalues of a symmetric 3x3 matrix (Jacobi rotations)."""
    a = [row[:] for row in m]
    for _ in range(50):
        off = max((abs(a[i][j]), i, j) for i in range(3) for j in range(3) if i < j)
        if off[0] < 1e-18:
            break
        _, p, q = off
        theta = 0.5 * math.atan2(2 * a[p][q], a[q][q] - a[p][p])
        c, s = math.cos(theta), math.sin(theta)
        j = [[1.0 if i == k else 0.0 for k in range(3)] for i in range(3)]
        j[p][p], j[q][q], j[p][q], j[q][p] = c, c, s, -s
        jt = [[j[k][i] for k in range(3)] for i in range(3)]
        a = mat_mul(jt, mat_mul(a, j))
    return sorted(a[i][i] for i in range(3))


def floats(text, what, errors):
    if text is None:
        errors.append(f'{what}: missing')
        return [0.0, 0.0, 0.0]
    if text != text.strip() or '  ' in text:
        errors.append(f'{what}: padded number "{text}"')
    return [float(x) for x in text.split()]


def check(path):
    errors = []
    raw = open(path, encoding='utf-8').read()
    for m in re.finditer(r'(\w+)="(\s[^"]*|[^"]*\s)"', raw):
        errors.append(f'padded attribute {m.group(1)}="{m.group(2)}"')
    root = ET.fromstring(raw)
    links = {l.get('name'): l for l in root.findall('link')}
    joints = root.findall('joint')
    children = {j.find('child').get('link') for j in joints}
    roots = [n for n in links if n not in children]
    if roots != ['torso']:
        errors.append(f'expected one root link "torso", found {roots}')

    revolute = [j.get('name') for j in joints if j.get('type') == 'revolute']
    expected = EXPECTED_JOINTS.get(os.path.basename(path))
    if expected is not None and revolute != expected:
        errors.append(f'revolute joints {revolute}, expected {expected}')
    for j in joints:
        if j.get('type') not in ('revolute', 'fixed'):
            errors.append(f'joint {j.get("name")}: unexpected type {j.get("type")}')
        if j.get('type') == 'revolute':
            lim = j.find('limit')
            if lim is None or any(lim.get(k) is None for k in ('lower', 'upper', 'effort', 'velocity')):
                errors.append(f'joint {j.get("name")}: incomplete <limit>')
            elif not float(lim.get('lower')) <= 0.0 <= float(lim.get('upper')):
                errors.append(f'joint {j.get("name")}: q = 0 outside [lower, upper]')

    # Forward kinematics at q = 0: pose of each link in the torso frame.
    pose = {'torso': ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.0, 0.0, 0.0])}
    pending = list(joints)
    while pending:
        j = next((j for j in pending if j.find('parent').get('link') in pose), None)
        if j is None:
            errors.append('links not connected to torso: ' + ', '.join(x.find('child').get('link') for x in pending))
            break
        pending.remove(j)
        r_p, p_p = pose[j.find('parent').get('link')]
        o = j.find('origin')
        xyz = floats(o.get('xyz'), f'joint {j.get("name")} xyz', errors)
        rpy = floats(o.get('rpy', '0 0 0'), f'joint {j.get("name")} rpy', errors)
        pose[j.find('child').get('link')] = (mat_mul(r_p, rpy_matrix(*rpy)),
                                              [a + b for a, b in zip(p_p, mat_vec(r_p, xyz))])

    total, first_moment, table = 0.0, [0.0, 0.0, 0.0], []
    for name, l in links.items():
        inertial = l.find('inertial')
        if inertial is None:
            continue
        m = float(inertial.find('mass').get('value'))
        if name in FOOT_CONTACTS or name.endswith('_contact'):
            errors.append(f'link {name}: contact point must be massless')
        i = inertial.find('inertia')
        ixx, ixy, ixz, iyy, iyz, izz = (float(i.get(k)) for k in ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz'))
        ev = sym_eigenvalues([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        if m <= 0 or ev[0] <= 0:
            errors.append(f'link {name}: mass {m}, principal inertia {ev}: not positive definite')
        elif ev[0] + ev[1] < ev[2] * (1 - TRIANGLE_TOL):
            errors.append(f'link {name}: principal inertia {ev} violates the triangle inequality')
        com = floats(inertial.find('origin').get('xyz'), f'link {name} com', errors)
        if name in pose:
            r, p = pose[name]
            c = [a + b for a, b in zip(p, mat_vec(r, com))]
            first_moment = [f + m * x for f, x in zip(first_moment, c)]
        total += m
        table.append((name, m))
    com = [f / total for f in first_moment] if total > 0 else [0, 0, 0]
    soles = {n: pose[n][1][2] for n in FOOT_CONTACTS if n in pose}
    if len(soles) != 4:
        errors.append(f'foot contact links missing: found {sorted(soles)}')
    for n in FOOT_CONTACTS:
        side = n.split('_')[0]
        if n in pose and f'{side}_foot' in pose:
            dx = pose[n][1][0] - pose[f'{side}_foot'][1][0]
            if (n.endswith('toe') and dx <= 0) or (n.endswith('heel') and dx >= 0):
                errors.append(f'{n}: not {"ahead of" if n.endswith("toe") else "behind"} the ankle')
    contacts = sorted(n for n in links if n.endswith('_contact'))
    head = pose.get('head_contact', (None, [0, 0, float('nan')]))[1][2]

    print(f'{path}: {len(revolute)} revolute joints, {len(links)} links, {len(contacts)} collision points')
    print(f'  total mass {total:.4f} kg; CoM at q = 0 (torso frame) ({com[0]:.4f}, {com[1]:.4f}, {com[2]:.4f}) m')
    if soles:
        print(f'  sole {-min(soles.values()):.4f} m below the torso origin; head contact {head:.4f} m above; '
              f'standing height {head - min(soles.values()):.4f} m; CoM {com[2] - min(soles.values()):.4f} m '
              f'above the sole')
    for e in errors:
        print('  ERROR: ' + e)
    return not errors


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    paths = argv[1:] or [os.path.join(here, n) for n in EXPECTED_JOINTS]
    ok = all([check(p) for p in paths])
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv))
