"""The robot apprentice node graph (rclpy nodes over fuzzy_core and rtx_sim).

One folder per concern (ARCHITECTURE.md at the workspace root draws the whole):

``nodes``
    the rclpy nodes, one thin file each, and their plumbing (spin, parameters, conversions);
``cores``
    what the nodes do, without ROS: the neuron's brain, memories, safety, TINMAN's plan and
    repeat buffer, camera backends, the scenario table;
``supervision``
    the graph's processes: which nodes (``graph_spec``), started, restarted and watched
    (``process_graph``), ``bringup``;
``recording``
    MCAP recordings and replay;
``report``
    the main job's report;
``job``
    the main job (``apprentice_scenario``) and its client of the graph;
``experiments``
    the thesis' chapter 6 experiments.
"""
