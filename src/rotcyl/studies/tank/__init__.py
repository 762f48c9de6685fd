"""Running on a tank to depletion (``rotcyl tank``): the whole loop.

``balance``  the tank's mass and energy balance, the result object and its tables
``response`` the engine's running speed and air per revolution over the supply states
``averaged`` the cycle-averaged tank run on those tables
``run``      the entry point: averaged or full coupled run
"""
