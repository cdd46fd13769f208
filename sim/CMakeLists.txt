# The simulation library, below every service: the benchmark task families (scenes, instructions, DAGs,
# oracle, reward). Services and tools use it; it depends only on common/.
add_subdirectory(tasks)
