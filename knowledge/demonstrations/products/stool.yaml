# A three-legged stool of this project's own (no study data): a square seat of 26 cm, three
# round legs 30 cm long on a circle of 9 cm radius, 120 degrees apart, each free to turn about
# its own axis.  Boxes only.
kind: product
version: 1
name: stool
root: /stool/seating
tolerance: {position_m: 0.015, orientation_deg: 20.0}
parts:
- {name: /stool/seating, type: seating, box_m: {min: [-0.13, 0.0, -0.13], max: [0.13, 0.02, 0.13]},
   symmetry: [{axis: y, order: 4}]}
- {name: /stool/leg1, type: leg, box_m: {min: [-0.02, 0.0, -0.02], max: [0.02, 0.30, 0.02]}, symmetry: [{axis: y, order: 0}]}
- {name: /stool/leg2, type: leg, box_m: {min: [-0.02, 0.0, -0.02], max: [0.02, 0.30, 0.02]}, symmetry: [{axis: y, order: 0}]}
- {name: /stool/leg3, type: leg, box_m: {min: [-0.02, 0.0, -0.02], max: [0.02, 0.30, 0.02]}, symmetry: [{axis: y, order: 0}]}
slots:   # at 90, 210 and 330 degrees on the circle, in the seat's x-z plane, their y away from the seat
- {id: c1, parent: /stool/seating, child_type: leg, position_m: [0.0, 0.0, 0.09], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c2, parent: /stool/seating, child_type: leg, position_m: [-0.07794, 0.0, -0.045], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
- {id: c3, parent: /stool/seating, child_type: leg, position_m: [0.07794, 0.0, -0.045], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0],
   dof: {rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]}}
