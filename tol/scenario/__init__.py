"""The paper's three test scenarios for learned controllers: a fixed target, a moving
target (a wheeled robot) and a robot following a robot that follows a target."""
