"""The robot apprentice node graph (rclpy nodes over fuzzy_core and rtx_sim)."""
