# The one settings reader (dsl/settings): each rule on its own, then golden tests of the exact
# messages of every settings file's reader (golden/NAME.toml → NAME.expected).
dorsa_add_test(settings_file_test SOURCES settings_file_test.cpp LIBS dorsa_settings dorsa_dsl)
dorsa_add_test(settings_golden_test SOURCES settings_golden_test.cpp
               LIBS dorsa_settings dorsa_dsl dorsa_engine)
