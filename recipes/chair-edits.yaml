kind: plan-edits
version: 1
product: chair
notes:
- made by cobot plan correct learned.yaml --seed 0 (the simulated user)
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
