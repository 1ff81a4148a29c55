"""Learning from demonstrations, part 2: assembly plans from symbols, correction by typed and
replayable edits, transfer to a similar product (see ``docs/plans.md``).

::

    learned = learn_from_synthetic("chair", demonstrations=3, seed=0)   # generate, detect, cluster, learn
    plan = replay(learned.plan, "recipes/chair-edits.yaml")             # the user's corrections
    write_plan("chair.yaml", plan)
    bench, report = transfer(plan, "bench", "/bench/seating", bench_parts)   # the back is dropped

numpy and PyYAML only (the learning pipeline also uses ``knowledge.demonstrations``); no
pybullet, no py_trees.  Execution in the simulated cell is ``skills.placement``.
"""

from knowledge.plans.edits import (
    OPS,
    Adjust,
    Create,
    Delete,
    Edit,
    LocatedEdit,
    Reassign,
    Reorder,
    SetDof,
    apply_edit,
    apply_edits,
    edit_as_dict,
    edit_from_dict,
    inline_edits,
    read_edits,
    replay,
    values_entered,
    write_edits,
)
from knowledge.plans.evaluation import (
    Quantities,
    cold_start_edits,
    corrections,
    effort,
    table_quantities,
)
from knowledge.plans.learning import LEARNERS, Fact, LearnReport, facts_of, learn_plan
from knowledge.plans.plan import Constraint, Dof, Part, Plan, PlanError, read_plan, write_plan
from knowledge.plans.reference import (
    PartGeometry,
    Reference,
    Slot,
    axis_error_deg,
    load_reference,
    match_slots,
    plan_reference,
    reference_file,
)
from knowledge.plans.transfer import TransferReport, default_mapping, transfer

__all__ = [
    "LEARNERS",
    "OPS",
    "Adjust",
    "Constraint",
    "Create",
    "Delete",
    "Dof",
    "Edit",
    "Fact",
    "LearnReport",
    "LocatedEdit",
    "Part",
    "PartGeometry",
    "Plan",
    "PlanError",
    "Quantities",
    "Reassign",
    "Reference",
    "Reorder",
    "SetDof",
    "Slot",
    "TransferReport",
    "apply_edit",
    "apply_edits",
    "axis_error_deg",
    "cold_start_edits",
    "corrections",
    "default_mapping",
    "edit_as_dict",
    "edit_from_dict",
    "effort",
    "facts_of",
    "inline_edits",
    "learn_plan",
    "load_reference",
    "match_slots",
    "plan_reference",
    "read_edits",
    "read_plan",
    "reference_file",
    "replay",
    "table_quantities",
    "transfer",
    "values_entered",
    "write_edits",
    "write_plan",
]
