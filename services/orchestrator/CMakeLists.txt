# Orchestrator: the public ExecuteTask API, the closed ExS2D loop and the task store.
add_subdirectory(store)
