# Google Benchmark programs: each prints absolute figures and the side-by-side ratio it claims.
find_package(benchmark REQUIRED)

add_executable(ray_caster_benchmark ray_caster_benchmark.cpp)
target_include_directories(ray_caster_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ray_caster_benchmark PRIVATE spherig_core benchmark::benchmark)

add_executable(refit_benchmark refit_benchmark.cpp)
target_include_directories(refit_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(refit_benchmark PRIVATE spherig_core Ceres::ceres benchmark::benchmark)
