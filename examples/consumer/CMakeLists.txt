# A project that uses an installed hddcal: cmake -DCMAKE_PREFIX_PATH=<prefix> ...
cmake_minimum_required(VERSION 3.20)
project(hddcal_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(hddcal 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hddcal::hddcal)
