# A project outside uavsec's tree that uses the installed package, as a downstream user would:
#   cmake -S tests/downstream -B BUILD -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.20)
project(uavsec_downstream LANGUAGES C CXX)

find_package(uavsec 0.2 CONFIG REQUIRED)

add_executable(downstream main.cc)
target_link_libraries(downstream PRIVATE uavsec::uavsec)
