# A project outside uavsec's tree that uses the installed package, as a downstream user would:
#   cmake -S tests/downstream -B BUILD -DCMAKE_PREFIX_PATH=PREFIX [-DUAVSEC_VERSION=X.Y]
cmake_minimum_required(VERSION 3.20)
project(uavsec_downstream LANGUAGES C CXX)

# The version the package must be compatible with (the test passes the build's own).
set(UAVSEC_VERSION "0.3" CACHE STRING "uavsec version to require")
find_package(uavsec ${UAVSEC_VERSION} CONFIG REQUIRED)

add_executable(downstream main.cc)
target_link_libraries(downstream PRIVATE uavsec::uavsec)
