gtr_add_stage(tabs SOURCES tab_writer.cpp tab_reader.cpp DEPS gtr::core)
