;; Tea -- the human's model of the robot.
;;
;; The human thinks the robot heats water only in the kettle (nobody showed
;; them the robot using the microwave). The difference is a stronger
;; precondition: `heat-water` takes a kettle here, any heater in the robot's
;; domain. Everything else is the same.

(define (domain tea)
  (:requirements :strips :typing :negative-preconditions)

  (:types
    cup heater - object
    kettle microwave - heater)

  (:predicates
    (works ?h - heater)
    (sugar-out)
    (hot-water)
    (used ?h - heater)
    (clean ?c - cup)
    (tea-in ?c - cup)
    (brewed)
    (sweet ?c - cup)
    (served))

  (:action heat-water
    :parameters (?h - kettle)
    :precondition (and (works ?h) (not (hot-water)) (not (brewed)))
    :effect (and (hot-water) (used ?h)))

  (:action brew
    :parameters (?c - cup)
    :precondition (and (hot-water) (clean ?c))
    :effect (and (not (hot-water)) (not (clean ?c)) (tea-in ?c) (brewed)))

  (:action sweeten
    :parameters (?c - cup)
    :precondition (and (tea-in ?c) (sugar-out))
    :effect (sweet ?c))

  (:action serve
    :parameters (?c - cup)
    :precondition (tea-in ?c)
    :effect (served))
)
