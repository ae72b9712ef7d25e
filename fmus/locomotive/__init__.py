"""Car body models: a rigid body on two bogies with its secondary suspension, the train's
longitudinal motion and the traction controller (Dumitru et al.'s 060-EA, Messouci's coach).
"""
