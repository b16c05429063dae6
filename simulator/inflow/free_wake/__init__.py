"""The free-vortex wake (``[models] inflow = "free-wake"``), the paper's forward-flight inflow.

:mod:`~simulator.inflow.free_wake.biot_savart`: the induced velocity of
straight vortex segments with Vatistas cores and their growth;
:mod:`~simulator.inflow.free_wake.geometry`: the vortex system of a blade
(bound circulation from the section lift, near-wake trailers and shed
vorticity, the rolled-up tip and inboard vortices with the shed vorticity
between them, the far wake), the relaxation of the
tip-vortex geometry and the induced inflow at the blade stations;
:mod:`~simulator.inflow.free_wake.rotor_wake`: the wake of a rotor response
(its configuration, its state between updates, the inflow table of the
rotor); :mod:`~simulator.inflow.free_wake.validation`: the wake of a
prescribed uniform loading in hover and forward flight, the reference
cases. The coupling with the trim is
:mod:`simulator.rotor.wake_trim`.
"""
