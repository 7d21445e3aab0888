"""The robot's memories: the Persistent Object Memory tree, short-term and skill memory."""
