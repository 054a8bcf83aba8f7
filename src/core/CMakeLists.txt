gtr_add_stage(core SOURCES atomic_file.cpp builtin_piece.cpp guitar.cpp hand_limits.cpp run_tasks.cpp score.cpp text.cpp)
