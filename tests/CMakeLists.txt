# One GoogleTest program per folder; drop a *_test.cc file in and it is built and registered.
capsim_add_test_dir(magnetics capsim::magnetics)
capsim_add_test_dir(controller capsim::controller capsim::magnetics)
# The hardware build's protocol, links, safety and control server (both configurations).
capsim_add_test_dir(hardware capsim::hardware capsim::scene Threads::Threads)
capsim_add_test_dir(scene capsim::scene)
if(CAPSIM_WITH_SIM)
  capsim_add_test_dir(tether capsim::tether capsim::sim)
  capsim_add_test_dir(sim capsim::sim)
  capsim_add_test_dir(render capsim::render)
  capsim_add_test_dir(sim_render capsim::sim_render)
  # End-to-end tests of the CLI; they run build/capsim, so they need it built first.
  capsim_add_test_dir(app capsim::sim_render capsim::sweep nlohmann_json::nlohmann_json)
  if(TARGET test_app)
    add_dependencies(test_app capsim capsim-control)
  endif()
  # capsim serve against capsim-control (runs both programs).
  capsim_add_test_dir(hardware/sim capsim::sim nlohmann_json::nlohmann_json)
  if(TARGET test_hardware_sim)
    add_dependencies(test_hardware_sim capsim capsim-control)
  endif()
endif()
