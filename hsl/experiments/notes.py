"""Commentary the report prints beside each experiment: how the setting differs from the paper."""

# Written by hand after reading the JSON of a full run; the numbers they cite are in the tables
# below them.  When a rerun changes what they describe, change them.

_SETTING = (
    "**Setting.** The papers' teachers were people teleoperating real robots; here the "
    "demonstrations come from each robot's oracle teacher with seeded, human-sized error, set "
    "when the robots were built and not tuned to any result: on hsr, MoveToLoc and "
    "MoveToPos drive the base with N(0, 3 mm) per axis and N(0, 0.3°) error (cut at 3σ), "
    "LocateDish pixels carry N(0, 1 px) noise, marker corners N(0, 0.5 px), 5% of perception "
    "calls miss, MoveBaseAbs has 2 mm / 0.06° localisation error; on fetch every subgoal is "
    "off by N(0, 5 mm) and every step's target by N(0, 2 mm) per axis. Tolerances are the "
    "sketches' (1 cm, 1°, as the paper). Demonstrations are added in 10 seeded orders; counts "
    "are mean ± standard error over orders. *Success* is the policy each order ends with (all "
    "skills learned, from the demonstrations that order needed) on 5 held-out seeds, pooled "
    "over orders; the plot's right panel is the policy from the first n demonstrations of one "
    "order on 10 held-out seeds."
)

CLEAR_TABLE = _SETTING + "\n\n" + (
    "**Against the paper.** hsl validates Clear Table with about half the paper's 11.2 "
    "demonstrations. Part of that is the learner, not the simulation: on the authors' own "
    "real-robot traces hsl needs 6.0 ± 1.7 too (last section). Validation is a weaker test "
    "than success: the policy at the exact count where every skill first validates clears "
    "the table in 88% of held-out episodes, the policy from 5 demonstrations in all 10.\n\n"
    "**Baselines.** The authors' learner stops at PlaceDish in 9 of 10 orders: it reads the "
    "dish and colour categories as numbers, and one quadratic in two numbers cannot give "
    "each (dish, colour) its own drop pose (table.hsl puts every cup colour on a spot of "
    "its own); one-hot categories can. With all 30 demonstrations its PlaceDish poses are "
    "off by 2.2 cm RMSE, which a drop into the bin forgives; trained on all 30 "
    "demonstrations in the orders that never validated, its policies succeed in 96% of "
    "episodes. Flat behaviour cloning (one model from the task "
    "argument, action count, previous action and its observation to the next action, same "
    "learner) never succeeds with up to 30 demonstrations: without the hierarchy it must "
    "learn from the counter alone where in a 2-to-6-dish episode it is; its episodes are "
    "capped at 4x the longest demonstration so that a lost policy does not run for the "
    "task's whole budget."
)

SET_TABLE = (
    "**Against the paper (Table III: past failed, new 19, joint failed, per-skill 11.6).** "
    "The same pattern: past data alone fails (MoveDish, MoveDishes, PickDish and PlaceDish "
    "differ between the tasks), joint fails at PlaceDish in every order (with both tasks' "
    "data one quadratic must give every (task, dish, colour) its own pose), new data alone "
    "needs 17.5 ± 2.5 and per-skill selection 12.1 ± 2.2. The skills that took past data "
    "are the ones the paper names: MoveHome, GraspDish, MoveToDish and MoveToLoc, each "
    "validated by the first Set Table demonstration; the task-specific four are learned "
    "from new data. Past-only policies put the dishes where Clear Table puts them, and "
    "joint ones fail every episode too (their PlaceDish poses are off by 1.2 cm RMSE held out, with "
    "all 30 demonstrations).\n\n"
    "**Baselines.** The authors' learner validates after 9.1 ± 2.5, earlier than hsl, but "
    "its policies succeed in 82% of held-out episodes (hsl: 92%): folds by step put steps of "
    "the held-out demonstration into training, so its validation passes before the skills "
    "generalise. Flat behaviour cloning never succeeds."
)

PYRAMID = (
    "**Against the paper (Pyramid2 16.5, Pyramid3 8.2, Pyramid4 5, Pyramid4 after "
    "Pyramid3 2.7).** The same order, at a smaller scale: taller pyramids need fewer "
    "demonstrations (each holds more placements, so more steps of every skill) and reuse "
    "of Pyramid3 data brings Pyramid4 to 2.0, the floor (cross-validation needs two "
    "demonstrations). Here only MoveToPos, the one skill whose arguments carry the "
    "teacher's placing error, needs more than that floor; the paper does not say which "
    "skills held its Pyramid2 back, so we cannot tell how much of the gap is the human "
    "teacher. Validation at the floor is a weak test: the Pyramid2 policies at the exact "
    "count succeed in 64% of held-out episodes, those from 5 demonstrations in all 10. "
    "Baselines were run on Pyramid3, the middle task. The zero-shot test matches the "
    "paper's claim: every skill trained on Pyramid2-4 builds Pyramid5, which it never "
    "saw, in 98 of 100 episodes."
)

FETCH = (
    "**The second paper's question, asked with imitation.** There, low-level skills "
    "learned by reinforcement on push and pick-and-place were reused on harder variants. "
    "Here every fetch sketch shares Reach, Where and Step, and each variant is learned "
    "with the base task's demonstrations as past data (per-skill selection) and without. "
    "Reuse works skill by skill: with past data Reach, Where and Step validate after the "
    "first demonstration of the variant (joint data for Reach on push_gate) instead of "
    "2-5.5. It does not lower the count, because the variant's own top skill "
    "(PushGate, PushGap, ...) needs 14-16 either way: its subgoal positions are learned "
    "from one row per demonstration, carrying the teacher's 5 mm subgoal error against a "
    "1 cm tolerance (robots/fetch/README.md: without the error push needs 7.8 ± 1.0). "
    "Success is 98-100% with and without reuse. Baselines were run on push: the authors' "
    "learner fails to validate Push in 6 of 10 orders; flat behaviour cloning never "
    "succeeds with up to 30 demonstrations."
)
