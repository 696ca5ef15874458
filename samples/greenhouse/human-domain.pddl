;; Greenhouse -- the human's model of the robot.
;;
;; The human knows the greenhouse: the pail, the hose on its reel, the heat
;; lamps. What the human does not know is that this robot can operate the
;; hose: in the human's model the robot's only way to water is the pail.
;; Same types, same predicates, same costs as the robot's domain -- the only
;; difference is that the `spray` action is missing.

(define (domain greenhouse)
  (:requirements :strips :typing :negative-preconditions
                 :conditional-effects :action-costs)

  (:types
    tool plant lamp - object
    pail hose - tool)

  (:predicates
    (stored ?p - pail)
    (at-hand ?t - tool)
    (shed-open)
    (watered ?x - plant)
    (burning ?x - plant)
    (covered ?l - lamp)
    (shattered ?l - lamp))

  (:functions (total-cost) - number)

  (:action fetch-pail
    :parameters (?p - pail)
    :precondition (stored ?p)
    :effect (and (not (stored ?p))
                 (at-hand ?p)
                 (shed-open)
                 (increase (total-cost) 2)))

  (:action pour
    :parameters (?p - pail ?x - plant)
    :precondition (at-hand ?p)
    :effect (and (watered ?x)
                 (increase (total-cost) 1)))
)
