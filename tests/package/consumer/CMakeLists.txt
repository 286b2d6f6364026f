# An outside project using the installed spherig package (tests/package/run_consumer.cmake
# installs it into a scratch prefix and builds this against it).
cmake_minimum_required(VERSION 3.22)
project(spherig_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(spherig 0.1 REQUIRED COMPONENTS skinning)

# The engine side: only the runtime, no tinygltf.
add_executable(consumer_runtime runtime_main.cpp)
target_link_libraries(consumer_runtime PRIVATE spherig::spherig)

# The tool side: loads a glTF file.
add_executable(consumer_gltf gltf_main.cpp)
target_link_libraries(consumer_gltf PRIVATE spherig::skinning)
