kind: plan
version: 1
product: chair
root: /chair/seating
parts:
- name: /chair/seating
  type: seating
- name: /chair/leg1
  type: leg
- name: /chair/leg2
  type: leg
- name: /chair/leg3
  type: leg
- name: /chair/leg4
  type: leg
- name: /chair/back
  type: back
constraints:
- child: /chair/back
  parent: /chair/seating
  symbol: C2
  position_m: [0.00073, -0.00085, 0.12016]
  quaternion_wxyz: [0.99995, 0.00126, -0.00492, -0.00834]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
- child: /chair/leg1
  parent: /chair/seating
  symbol: C3
  position_m: [-0.11699, 0.00131, 0.11524]
  quaternion_wxyz: [0.00329, 0.9999, -0.00288, -0.01338]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg2
  parent: /chair/seating
  symbol: C4
  position_m: [-0.11614, 0.00023, -0.11425]
  quaternion_wxyz: [0.00046, -0.99976, -0.00381, 0.02177]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg3
  parent: /chair/seating
  symbol: C6
  position_m: [0.11384, -5.0e-05, -0.11513]
  quaternion_wxyz: [0.00036, -0.99914, 0.00645, -0.0409]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg4
  parent: /chair/seating
  symbol: C5
  position_m: [0.11422, -0.00254, 0.1153]
  quaternion_wxyz: [0.00189, -0.99941, 0.00309, -0.03428]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
steps: [/chair/leg1, /chair/leg2, /chair/leg3, /chair/leg4, /chair/back]
provenance:
- learned from 3 synthetic chair demonstrations (seed 0; CRF detection, k-means symbols) by the precedence learner
edits:
- op: dof
  child: /chair/leg1
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg2
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg3
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg4
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
