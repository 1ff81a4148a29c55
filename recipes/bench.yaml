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
  symbol: C2
  position_m: [-0.0689, -0.02005, 0.06895]
  quaternion_wxyz: [0.01946, 0.99945, 0.01198, -0.02413]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg2
  parent: /bench/seating
  symbol: C3
  position_m: [-0.06802, -0.01285, -0.06652]
  quaternion_wxyz: [0.00012, 0.99928, 0.03372, 0.01718]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg3
  parent: /bench/seating
  symbol: C5
  position_m: [0.0636, -0.01857, 0.07311]
  quaternion_wxyz: [0.0043, 0.99933, -0.02285, -0.02812]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- child: /bench/leg4
  parent: /bench/seating
  symbol: C4
  position_m: [0.07101, -0.01153, -0.07379]
  quaternion_wxyz: [0.01523, 0.99988, 0.00198, 0.00286]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
steps: [/bench/leg1, /bench/leg4, /bench/leg2, /bench/leg3]
provenance:
- learned from 3 human synthetic chair demonstrations (seed 0; CRF detection, k-means symbols) by the precedence
  learner
- 'transferred from the chair plan: /chair/leg1 -> /bench/leg1, /chair/leg2 -> /bench/leg2, /chair/leg3 -> /bench/leg3,
  /chair/leg4 -> /bench/leg4, /chair/seating -> /bench/seating; dropped /chair/back'
edits:
- op: adjust
  child: /bench/leg1
  position_m: [-0.0689, -0.02005, 0.06895]
  quaternion_wxyz: [0.01946, 0.99945, 0.01198, -0.02413]
- op: adjust
  child: /bench/leg2
  position_m: [-0.06802, -0.01285, -0.06652]
  quaternion_wxyz: [0.00012, 0.99928, 0.03372, 0.01718]
- op: adjust
  child: /bench/leg3
  position_m: [0.0636, -0.01857, 0.07311]
  quaternion_wxyz: [0.0043, 0.99933, -0.02285, -0.02812]
- op: adjust
  child: /bench/leg4
  position_m: [0.07101, -0.01153, -0.07379]
  quaternion_wxyz: [0.01523, 0.99988, 0.00198, 0.00286]
