;; Kitchen -- the human's model of the robot.
;;
;; The human believes the robot can also load the dishwasher and run it (the
;; previous robot model in this kitchen could). This is a phantom action:
;; `run-dishwasher` exists only in the human's head. Everything else is
;; identical to the robot's domain.

(define (domain kitchen)
  (:requirements :strips :typing)

  (:types mug appliance - object)

  (:predicates
    (dirty ?m - mug)
    (clean ?m - mug)
    (sink-wet)
    (plugged-in ?a - appliance)
    (ran ?a - appliance))

  (:action hand-wash
    :parameters (?m - mug)
    :precondition (dirty ?m)
    :effect (and (not (dirty ?m)) (clean ?m) (sink-wet)))

  ;; The phantom: put the mug in the dishwasher and run a cycle.
  (:action run-dishwasher
    :parameters (?m - mug ?a - appliance)
    :precondition (and (dirty ?m) (plugged-in ?a))
    :effect (and (not (dirty ?m)) (clean ?m) (ran ?a)))
)
