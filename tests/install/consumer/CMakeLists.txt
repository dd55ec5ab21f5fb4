# A program of someone else's, built against the installed pa10cal package.
cmake_minimum_required(VERSION 3.25)
project(pa10cal_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pa10cal 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pa10::runtime)
