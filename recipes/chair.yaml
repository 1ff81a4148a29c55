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
  symbol: C1
  position_m: [0.00771, 0.0037, 0.12065]
  quaternion_wxyz: [0.99942, 0.00848, 0.00626, 0.0323]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
- child: /chair/leg1
  parent: /chair/seating
  symbol: C2
  position_m: [-0.11324, 0.00452, 0.11547]
  quaternion_wxyz: [0.00336, 0.9992, 0.01741, 0.03576]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg2
  parent: /chair/seating
  symbol: C3
  position_m: [-0.11699, -0.00118, -0.11182]
  quaternion_wxyz: [0.0262, -0.99761, -0.01277, 0.06268]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg3
  parent: /chair/seating
  symbol: C5
  position_m: [0.1177, 0.00107, 0.11678]
  quaternion_wxyz: [0.02643, 0.99963, 0.00417, -0.00548]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /chair/leg4
  parent: /chair/seating
  symbol: C4
  position_m: [0.10954, -0.00639, -0.11185]
  quaternion_wxyz: [0.00494, -0.9998, -0.00988, 0.01658]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
steps: [/chair/leg1, /chair/leg4, /chair/leg2, /chair/leg3, /chair/back]
provenance:
- learned from 3 human synthetic chair demonstrations (seed 0; CRF detection, k-means symbols) by the precedence
  learner
edits:
- op: adjust
  child: /chair/leg1
  position_m: [-0.11324, 0.00452, 0.11547]
  quaternion_wxyz: [0.00336, 0.9992, 0.01741, 0.03576]
- op: dof
  child: /chair/leg1
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg2
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: adjust
  child: /chair/leg3
  position_m: [0.1177, 0.00107, 0.11678]
  quaternion_wxyz: [0.02643, 0.99963, 0.00417, -0.00548]
- op: dof
  child: /chair/leg3
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: adjust
  child: /chair/leg4
  position_m: [0.10954, -0.00639, -0.11185]
  quaternion_wxyz: [0.00494, -0.9998, -0.00988, 0.01658]
- op: dof
  child: /chair/leg4
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
