gtr_add_stage(ik SOURCES skeleton.cpp fabrik.cpp arm_ik.cpp scene.cpp motion.cpp motion_sequence.cpp hand_shifts.cpp presses.cpp strokes.cpp palm.cpp bvh.cpp DEPS gtr::fingering gtr::core glm::glm)
