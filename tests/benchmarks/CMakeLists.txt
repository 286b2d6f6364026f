# Google Benchmark programs: each prints absolute figures and the side-by-side ratio it claims.
find_package(benchmark REQUIRED)

add_executable(ray_caster_benchmark ray_caster_benchmark.cpp)
target_include_directories(ray_caster_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ray_caster_benchmark PRIVATE spherig_core benchmark::benchmark)

# Full-mesh LBS vs a streaming copy of the same bytes, and subset LBS cost per vertex.
add_executable(skinning_benchmark skinning_benchmark.cpp)
target_link_libraries(skinning_benchmark PRIVATE spherig_skinning spherig_core benchmark::benchmark)
target_compile_definitions(skinning_benchmark PRIVATE SPHERIG_SHARED_DATA_DIR="${SPHERIG_SHARED_DATA_DIR}")

# Self-collision query: region-box broad phase vs all pairs.
add_executable(collision_benchmark collision_benchmark.cpp)
target_include_directories(collision_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(collision_benchmark PRIVATE spherig_core benchmark::benchmark)

# Closed-form refit vs Ceres refinement choices, per frame.
add_executable(refit_benchmark refit_benchmark.cpp)
target_include_directories(refit_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(refit_benchmark PRIVATE spherig_core Ceres::ceres benchmark::benchmark)

# Whole-character per-frame update (closed form, Ceres, rigid) vs full-mesh LBS of the same frames.
add_executable(refit_character_benchmark refit_character_benchmark.cpp)
target_link_libraries(refit_character_benchmark PRIVATE spherig_skinning spherig_core benchmark::benchmark)
target_compile_definitions(refit_character_benchmark PRIVATE SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}"
                           SPHERIG_SHARED_DATA_DIR="${SPHERIG_SHARED_DATA_DIR}")
# Exact triangle-level contact between region pairs: rtcCollide vs all pairs of boxes.
add_executable(exact_contact_benchmark exact_contact_benchmark.cpp)
target_include_directories(exact_contact_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(exact_contact_benchmark PRIVATE spherig_core benchmark::benchmark)

# Renderer: ms per frame of the humanoid rest fit by size, spp, translucency; sphere cost ratio.
add_executable(render_benchmark render_benchmark.cpp)
target_link_libraries(render_benchmark PRIVATE spherig_skinning spherig_core benchmark::benchmark)
target_compile_definitions(render_benchmark PRIVATE SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}")

# Crowds: characters refitted and queried per second with 1 and 2 threads, cost from 1 to 1,000.
# The legacy per-character layout beside RigInstance's block needs CrowdUpdater's TBB loop.
find_package(TBB REQUIRED)
add_executable(crowd_benchmark crowd_benchmark.cpp ../support/allocation_counter.cpp)
target_include_directories(crowd_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(crowd_benchmark PRIVATE spherig_skinning spherig_runtime spherig_core benchmark::benchmark
                      TBB::tbb)
target_compile_definitions(crowd_benchmark PRIVATE SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}")

# Time per frame (refit + sphere self-collision) of random joint rotations vs the clip frames.
add_executable(stress_benchmark stress_benchmark.cpp)
target_include_directories(stress_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(stress_benchmark PRIVATE spherig_skinning spherig_core benchmark::benchmark)
target_compile_definitions(stress_benchmark PRIVATE SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}")
