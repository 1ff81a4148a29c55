# The study's chair: a square seating, four legs (interchangeable, one per corner slot) and a back.
# With the 3rdHand data folder, the study's meshes, slots and tolerance (chair_bench_constraints.yaml,
# product "chair") replace the approximate geometry below, which is this project's own.
kind: product
version: 1
name: chair
root: /chair/seating
study_reference: chair
tolerance: {position_m: 0.015, orientation_deg: 20.0}
parts:
- {name: /chair/seating, type: seating, box_m: {min: [-0.15, 0.0, -0.15], max: [0.15, 0.02, 0.15]},
   symmetry: [{axis: y, order: 4}]}
- {name: /chair/leg1, type: leg, box_m: {min: [-0.04, 0.0, -0.04], max: [0.04, 0.28, 0.04]}, symmetry: [{axis: y, order: 4}]}
- {name: /chair/leg2, type: leg, box_m: {min: [-0.04, 0.0, -0.04], max: [0.04, 0.28, 0.04]}, symmetry: [{axis: y, order: 4}]}
- {name: /chair/leg3, type: leg, box_m: {min: [-0.04, 0.0, -0.04], max: [0.04, 0.28, 0.04]}, symmetry: [{axis: y, order: 4}]}
- {name: /chair/leg4, type: leg, box_m: {min: [-0.04, 0.0, -0.04], max: [0.04, 0.28, 0.04]}, symmetry: [{axis: y, order: 4}]}
- {name: /chair/back, type: back, box_m: {min: [-0.19, 0.015, -0.015], max: [0.19, 0.435, 0.015]}}   # no symmetry
slots:   # legs under the seat corners (their y away from the seat), the back on an edge
- {id: c0, parent: /chair/seating, child_type: back, position_m: [0.0, 0.0, 0.125], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}
- {id: c1, parent: /chair/seating, child_type: leg, position_m: [0.11, 0.0, -0.11], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c2, parent: /chair/seating, child_type: leg, position_m: [-0.11, 0.0, 0.11], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c3, parent: /chair/seating, child_type: leg, position_m: [-0.11, 0.0, -0.11], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c4, parent: /chair/seating, child_type: leg, position_m: [0.11, 0.0, 0.11], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
