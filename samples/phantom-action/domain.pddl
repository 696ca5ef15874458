;; Kitchen -- the robot's own model.
;;
;; A dirty mug has to be cleaned. This robot can only wash it by hand in the
;; sink, which leaves the sink wet. The kitchen also has a dishwasher (it is
;; plugged in), but the robot has no skill for loading and running it: there
;; is no such action here, although the predicates that describe the
;; dishwasher are declared, because the dishwasher is part of the world.

(define (domain kitchen)
  (:requirements :strips :typing)

  (:types mug appliance - object)

  (:predicates
    (dirty ?m - mug)
    (clean ?m - mug)
    (sink-wet)                   ; water has been splashed around the sink
    (plugged-in ?a - appliance)  ; the appliance has power (nothing changes it)
    (ran ?a - appliance))        ; the appliance has run a cycle

  (:action hand-wash
    :parameters (?m - mug)
    :precondition (dirty ?m)
    :effect (and (not (dirty ?m)) (clean ?m) (sink-wet)))
)
