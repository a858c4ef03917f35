"""Starting and watching the graph's processes (the workspace's launch in wheel mode).

``graph_spec`` says which nodes make the 2D and 3D graphs and with which parameters;
``node_spec`` describes one node (executable, name, parameters, remappings, policy);
``process_graph`` starts them as processes, restarts and respawns them, keeps warm spares
(``warm_spare`` is the spare's side); ``dds_ports`` and ``fastdds_shm`` give a replacement
process a fresh DDS participant and clean up the shared memory of killed ones; ``bringup`` is
the ``ros2 run eye_arm_nodes bringup`` executable.
"""
