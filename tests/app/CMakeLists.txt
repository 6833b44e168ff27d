panservo_test(test_app test_scene.cpp test_cli.cpp LIBS panservo_app)
