# A lab's own project, built against an installed libotforce with find_package.
cmake_minimum_required(VERSION 3.25)
project(otforce_consumer LANGUAGES C)
find_package(otforce 0.1 CONFIG REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE otforce::otforce otforce::otforce_drivers)
