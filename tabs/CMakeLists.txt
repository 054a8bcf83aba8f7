gtr_add_stage(tabs SOURCES tab_writer.cpp DEPS gtr::core)
