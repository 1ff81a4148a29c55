# The study's bench: a square seating on four legs (interchangeable, one per corner slot).
# With the 3rdHand data folder, the study's meshes, slots and tolerance (chair_bench_constraints.yaml,
# product "bench") replace the approximate geometry below, which is this project's own.
kind: product
version: 1
name: bench
root: /bench/seating
study_reference: bench
tolerance: {position_m: 0.015, orientation_deg: 20.0}
parts:
- {name: /bench/seating, type: seating, box_m: {min: [-0.15, -0.02, -0.15], max: [0.15, 0.02, 0.15]},
   symmetry: [{axis: y, order: 4}]}
- {name: /bench/leg1, type: leg, box_m: {min: [-0.03, 0.0, -0.03], max: [0.03, 0.30, 0.03]}, symmetry: [{axis: y, order: 4}]}
- {name: /bench/leg2, type: leg, box_m: {min: [-0.03, 0.0, -0.03], max: [0.03, 0.30, 0.03]}, symmetry: [{axis: y, order: 4}]}
- {name: /bench/leg3, type: leg, box_m: {min: [-0.03, 0.0, -0.03], max: [0.03, 0.30, 0.03]}, symmetry: [{axis: y, order: 4}]}
- {name: /bench/leg4, type: leg, box_m: {min: [-0.03, 0.0, -0.03], max: [0.03, 0.30, 0.03]}, symmetry: [{axis: y, order: 4}]}
slots:
- {id: c1, parent: /bench/seating, child_type: leg, position_m: [0.075, -0.02, -0.075], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c2, parent: /bench/seating, child_type: leg, position_m: [-0.075, -0.02, 0.075], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c3, parent: /bench/seating, child_type: leg, position_m: [-0.075, -0.02, -0.075], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c4, parent: /bench/seating, child_type: leg, position_m: [0.075, -0.02, 0.075], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
