# A standalone project on an installed hrssm:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<hrssm install prefix>
#   cmake --build build-embed && build-embed/embed_example policy.hrssm cartpole_swingup
cmake_minimum_required(VERSION 3.18)
project(hrssm_embed_example LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hrssm 0.1 REQUIRED COMPONENTS agent)

add_executable(embed_example embed_example.cpp)
target_link_libraries(embed_example PRIVATE hrssm::agent)
