# Google Benchmark programs: each prints absolute figures and the side-by-side ratio it claims.
find_package(benchmark REQUIRED)

add_executable(ray_caster_benchmark ray_caster_benchmark.cpp)
target_include_directories(ray_caster_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ray_caster_benchmark PRIVATE spherig_core benchmark::benchmark)

add_executable(exact_contact_benchmark exact_contact_benchmark.cpp)
target_include_directories(exact_contact_benchmark PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(exact_contact_benchmark PRIVATE spherig_core benchmark::benchmark)
