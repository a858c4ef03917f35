"""The main job and its client of the graph.

``apprentice_scenario`` brings the graph up and drives it through the whole scenario over
``graph_client``, an rclpy client of TINMAN, the neuron and the master.
"""
