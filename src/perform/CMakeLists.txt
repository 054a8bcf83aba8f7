gtr_add_stage(perform SOURCES ideal_performance.cpp performance.cpp report.cpp transport.cpp voices.cpp live_hands.cpp live_ledger.cpp live_performer.cpp rehearse.cpp stream.cpp
              DEPS gtr::ik gtr::fingering gtr::core nlohmann_json::nlohmann_json)
