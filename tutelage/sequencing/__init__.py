"""Movement primitives (scripted and learned) and the state chart that sequences them."""
