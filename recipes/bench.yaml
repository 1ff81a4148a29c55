kind: plan
version: 1
product: bench
root: /bench/seating
parts:
- name: /bench/seating
  type: seating
- name: /bench/leg1
  type: leg
- name: /bench/leg2
  type: leg
- name: /bench/leg3
  type: leg
- name: /bench/leg4
  type: leg
constraints:
- child: /bench/leg1
  parent: /bench/seating
  symbol: C3
  position_m: [-0.07, -0.015, 0.07]
  quaternion_wxyz: [0.00329, 0.9999, -0.00288, -0.01338]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg2
  parent: /bench/seating
  symbol: C4
  position_m: [-0.07, -0.015, -0.07]
  quaternion_wxyz: [0.00046, -0.99976, -0.00381, 0.02177]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg3
  parent: /bench/seating
  symbol: C6
  position_m: [0.07, -0.015, -0.07]
  quaternion_wxyz: [0.00036, -0.99914, 0.00645, -0.0409]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg4
  parent: /bench/seating
  symbol: C5
  position_m: [0.07, -0.015, 0.07]
  quaternion_wxyz: [0.00189, -0.99941, 0.00309, -0.03428]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
steps: [/bench/leg1, /bench/leg2, /bench/leg3, /bench/leg4]
provenance:
- learned from 3 synthetic chair demonstrations (seed 0; CRF detection, k-means symbols) by the precedence learner
- 'transferred from the chair plan: /chair/leg1 -> /bench/leg1, /chair/leg2 -> /bench/leg2, /chair/leg3 -> /bench/leg3,
  /chair/leg4 -> /bench/leg4, /chair/seating -> /bench/seating; dropped /chair/back'
edits:
- op: adjust
  child: /bench/leg1
  position_m: [-0.07, -0.015, 0.07]
- op: adjust
  child: /bench/leg2
  position_m: [-0.07, -0.015, -0.07]
- op: adjust
  child: /bench/leg3
  position_m: [0.07, -0.015, -0.07]
- op: adjust
  child: /bench/leg4
  position_m: [0.07, -0.015, 0.07]
