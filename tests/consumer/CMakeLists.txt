# A tiny program built against an installed tpde, as a user of the library would (ctest runs it).
cmake_minimum_required(VERSION 3.22)
project(tpde-consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(tpde REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tpde::tpde)
