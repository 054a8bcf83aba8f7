gtr_add_stage(tabs SOURCES tab_writer.cpp tab_reader.cpp musicxml.cpp xml_dom.cpp DEPS gtr::core)
