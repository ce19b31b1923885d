# Parameter sweeps: the plan (the product of --set value lists, trials, shards), the runner that
# makes each run a child process of capsim, and sweep.csv / sweep.json.
capsim_add_library(sweep ${CMAKE_CURRENT_SOURCE_DIR} capsim::sim capsim::scene nlohmann_json::nlohmann_json)
