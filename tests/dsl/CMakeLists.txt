# The therapy language: grammar, checker, profiles, diagnostics (golden), robustness, the shared
# "did you mean", and the
# `dorsa check` command run as a real process.
dorsa_add_test(dsl_grammar_test SOURCES grammar_test.cpp LIBS dorsa_dsl Boost::headers)
dorsa_add_test(dsl_checker_test SOURCES checker_test.cpp LIBS dorsa_dsl fmt::fmt)
dorsa_add_test(dsl_profile_test SOURCES profile_test.cpp LIBS dorsa_dsl)
dorsa_add_test(dsl_golden_test SOURCES golden_test.cpp LIBS dorsa_dsl)
dorsa_add_test(dsl_robustness_test SOURCES robustness_test.cpp LIBS dorsa_dsl)
dorsa_add_test(dsl_closest_word_test SOURCES closest_word_test.cpp LIBS dorsa_dsl)
dorsa_add_test(dsl_check_command_test SOURCES check_command_test.cpp LIBS)
target_compile_definitions(dsl_check_command_test PRIVATE DORSA_EXECUTABLE="$<TARGET_FILE:dorsa>")
add_dependencies(dsl_check_command_test dorsa)
