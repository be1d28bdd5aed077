# The console: its screen models alone (what is shown), and the real console driven in tmux.
dorsa_add_test(console_model_test
  SOURCES screen_model_test.cpp triple_buffer_test.cpp
  LIBS dorsa_console_model
  PROPERTIES LABELS "console")

if(TARGET dorsa)
  dorsa_add_test(console_tmux_test
    SOURCES console_tmux_test.cpp
    LIBS nlohmann_json::nlohmann_json
    PROPERTIES LABELS "console;end-to-end" TIMEOUT 180)
  target_compile_definitions(console_tmux_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
  add_dependencies(console_tmux_test dorsa)
endif()
