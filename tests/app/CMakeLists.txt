# The default scene names a plugin's plant, so the plugins are linked in.
panservo_test(test_app test_scene.cpp test_cli.cpp test_params.cpp test_grid.cpp test_sweep.cpp
  test_certify.cpp test_certify_prove.cpp test_recipes.cpp LIBS panservo_app panservo_plugins)
add_dependencies(test_app panservo)
