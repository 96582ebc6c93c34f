# A user's project: finds the installed package and links both libraries.
cmake_minimum_required(VERSION 3.18)
project(aeroserv_consumer C)
find_package(aeroserv 0.1 REQUIRED)
add_executable(consumer_shared consumer.c)
target_link_libraries(consumer_shared PRIVATE aeroserv::aeroserv)
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE aeroserv::aeroserv_static)
