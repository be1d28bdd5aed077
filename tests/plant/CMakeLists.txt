# The simulated plant's tests, on the real MuJoCo model and the real files of models/.
dorsa_add_test(plant_model_test SOURCES model_test.cpp LIBS dorsa_engine_plant)
dorsa_add_test(plant_motor_test SOURCES motor_test.cpp LIBS dorsa_engine_plant fmt::fmt)
dorsa_add_test(plant_sensor_test SOURCES sensor_test.cpp LIBS dorsa_engine_plant)
dorsa_add_test(plant_body_test SOURCES body_test.cpp LIBS dorsa_engine_plant fmt::fmt)
dorsa_add_test(plant_kinematic_map_test SOURCES kinematic_map_test.cpp LIBS dorsa_engine_plant dorsa_engine_tools)
dorsa_add_test(plant_closed_loop_test SOURCES closed_loop_test.cpp LIBS dorsa_engine_plant)
dorsa_add_test(plant_nominal_model_test SOURCES nominal_model_test.cpp LIBS dorsa_engine_plant)
dorsa_add_test(plant_chain_estimator_test SOURCES chain_estimator_test.cpp LIBS dorsa_engine_loop)
